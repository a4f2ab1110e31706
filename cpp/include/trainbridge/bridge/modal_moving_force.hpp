#pragma once
// Moving-force response of a linear bridge by modal superposition with an exact discrete
// propagator per mode, for every axle of several trains at several speeds in one call.
//
// Each mode i obeys q'' + 2 zeta w q' + w^2 q = p_i(t), with the modal load p_i taken piecewise
// linear in time between the samples t_n = n dt (the FE path also takes the load at the samples).
// For such a load the response at the samples follows exactly from a two-term recursion (Nigam &
// Jennings 1969; Chopra, Dynamics of Structures, 4th ed., section 5.2, Table 5.2.1): no period
// error, no numerical damping, at any dt. The acceleration at a sample is the equation of motion
// there, q'' = p - 2 zeta w q' - w^2 q.
//
// The modal load of an axle is its wheel forces on the deck channels (vertical, roll, lateral)
// times the mode's deck motion at the contact, interpolated exactly as interpolate_contact does for
// the FE path (the Hermite or linear rule of the track line): within a track segment that motion is
// a cubic in the local abscissa, whose coefficients are tabulated once per segment and mode.
//
// Peaks are taken over linear read-outs of the modal state given as rows (n_rows x m): deck
// displacement rows on q (largest value per group, e.g. per span), deck acceleration rows on the
// filtered modal accelerations (largest magnitude), twist rows on q (largest magnitude). The
// acceleration filter is a zero-phase second-order-section cascade (the scipy sosfiltfilt
// algorithm, odd extension, steady-state initial conditions), applied to the modal accelerations:
// the filter is linear, so filtering the modal signals and combining them is exactly filtering the
// combined node signals. Scratch is allocated once per call (per worker), nothing per step.
#include <memory>
#include <vector>

#include "trainbridge/bridge/bridge_model.hpp"
#include "trainbridge/common/types.hpp"

namespace trainbridge::bridge {

// q_{n+1} = a q_n + b v_n + c p_n + d p_{n+1};  v_{n+1} = ad q_n + bd v_n + cd p_n + dd p_{n+1}
// for q'' + 2 zeta omega q' + omega^2 q = p (unit modal mass), p linear over the step.
struct ExactStep {
  double a = 0, b = 0, c = 0, d = 0;
  double ad = 0, bd = 0, cd = 0, dd = 0;
};
// omega > 0, 0 <= zeta < 1, dt > 0 (InputError otherwise).
ExactStep exact_step(double omega, double zeta, double dt);

// A cascade of second-order sections (rows b0 b1 b2 a0 a1 a2, a0 = 1) with its steady-state
// initial conditions per section (scipy.signal.sosfilt_zi), run forward and backward as
// scipy.signal.sosfiltfilt(sos, x, padtype="odd", padlen=min(padlen, n - 1)). No sections: no
// filter (identity).
struct ZeroPhaseFilter {
  RowMatrix sos;  // n_sections x 6
  RowMatrix zi;   // n_sections x 2
  Index padlen = 0;
};
// Filters x[0], x[stride], ..., x[(n-1) stride] in place; scratch holds n + 2 padlen doubles.
void zero_phase_filter(const ZeroPhaseFilter& filter, double* x, Index n, Index stride, double* scratch);

// The modes and how their response is read out.
struct MovingForceModel {
  std::shared_ptr<const BridgeModel> model;
  int track_line = 0;
  Matrix shapes;  // n_free x m, mass-normalised
  Vector omega;   // m, rad/s
  Vector zeta;    // m
  RowMatrix displacement_rows;            // n_d x m on q: downward deck deflection
  std::vector<int> displacement_group;    // n_d, in [0, n_groups)
  int n_groups = 1;
  RowMatrix acceleration_rows;            // n_a x m on filtered q''
  std::vector<int> acceleration_filter;   // n_a, index into filters
  std::vector<int> acceleration_group;    // n_a or empty: rows searched together (e.g. per span)
  std::vector<ZeroPhaseFilter> filters;
  RowMatrix twist_rows;                   // n_t x m on q
  // Optional (0 columns: none): the static response of the modes left out, per read-out row, as
  // residual influence vectors (n_free x n_d, n_free x n_t): rho_r = K^-1 L_r^T - Phi W^-2 Phi^T L_r^T
  // for the row's functional L_r of the displacements. The displacement and twist read-outs are
  // then R_r q + rho_r . f(t) (the mode-acceleration method: the modes kept respond dynamically,
  // the others quasi-statically), which removes the truncation error of the static part.
  Matrix displacement_residual;
  Matrix twist_residual;
};

// The cases: every train at every speed. Axle data concatenated train by train.
struct MovingForceCases {
  std::vector<Index> train_first;     // n_trains + 1: axles of train k are [first[k], first[k+1])
  std::vector<double> axle_offset;    // behind the train front [m]
  std::vector<double> axle_channel;   // 3 per axle: load on the deck channels (vertical, roll, lateral)
  std::vector<double> speed;          // n_speeds [m/s]
  std::vector<double> dt;             // n_speeds [s]
  std::vector<double> front_at_t0;    // n_speeds: train front abscissa at t = 0 [m]
  std::vector<Index> n_samples;       // n_trains x n_speeds (the run ends when the last axle has left)
  Index n_trains() const { return static_cast<Index>(train_first.size()) - 1; }
  Index n_speeds() const { return static_cast<Index>(speed.size()); }
};

// Peaks per case (case = train * n_speeds + speed); arrays owned by the caller. Row and sample
// index -1 where nothing was evaluated (no rows). Histories: per case a pointer (or null) to
// n_samples x m of q, and to n_filters x n_samples x m of filtered q''.
struct MovingForcePeaks {
  double* displacement = nullptr;  // n_cases x n_groups
  Index* displacement_row = nullptr;
  Index* displacement_sample = nullptr;
  double* acceleration = nullptr;  // n_cases
  Index* acceleration_row = nullptr;
  Index* acceleration_sample = nullptr;
  double* twist = nullptr;  // n_cases
  Index* twist_row = nullptr;
  Index* twist_sample = nullptr;
  std::vector<double*> modal_displacement;  // n_cases or empty
  std::vector<double*> modal_acceleration;  // n_cases or empty
};

// Runs every case; `threads` workers (1: this thread). Throws InputError on inconsistent input.
void run_moving_force_cases(const MovingForceModel& model, const MovingForceCases& cases, MovingForcePeaks& peaks,
                            int threads = 1);

// The quasi-static pass of the same trains: with `influence` (n_free x n_r) the influence vectors
// of n_r read-outs (column r = K^-1 e_r, so that read-out r of a load vector f is influence_r . f),
// the largest read-out per group over the train front positions front_start[k] + j spacing[k],
// j < n_positions[k], with the wheel loads of `cases` distributed as in a pass. peak, row and
// position index per (train, group); row -1 where no axle was on the line.
void static_influence_peaks(const BridgeModel& model, int track_line, const Matrix& influence,
                            const std::vector<int>& group, int n_groups, const MovingForceCases& cases,
                            const std::vector<double>& front_start, const std::vector<double>& spacing,
                            const std::vector<Index>& n_positions, double* peak, Index* row, Index* position);

}  // namespace trainbridge::bridge
