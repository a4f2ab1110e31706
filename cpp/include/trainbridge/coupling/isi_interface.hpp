#pragma once
// The convergence measure of the inter-system iteration (ISI), defined once: the sums over the
// exchanged whole-run histories that its stop test needs, and the quasi-Newton update, each in one
// pass over memory and without temporaries (the arrays are tens of MB; numpy would make one
// temporary and one pass per operation).
//
// The sums are (per column of a row of channels, summed at the end):
//   force residual   residual = target - input,   sum residual^2,   sum (forces - static)^2
//   deck change      sum (deck - before)^2,       sum deck^2        (per deck channel)
// InterfaceSweep takes them inside a vehicle pass, block by block while the histories are in
// cache (a vehicle::PassObserver); force_residual and deck_change over whole arrays.
#include <memory>
#include <vector>

#include "trainbridge/common/channels.hpp"
#include "trainbridge/common/types.hpp"
#include "trainbridge/vehicle/vehicle_integrator.hpp"

namespace trainbridge::coupling {

// Adds over n_rows rows of n_cols values (row strides in values) to the per-column sums
// residual2[j] += (target - input)^2 and dynamic2[j] += (forces - static_forces[j])^2, writing
// residual = target - input (residual may alias target or input).
void accumulate_force_residual(const double* target, Index target_stride, const double* input, Index input_stride,
                               const double* forces, Index forces_stride, const double* static_forces,
                               double* residual, Index residual_stride, Index n_rows, Index n_cols,
                               double* residual2, double* dynamic2);

// Adds over n_rows rows of n_cols values to change2[j] += (deck - before)^2 (before null: zero)
// and norm2[j] += deck^2.
void accumulate_deck_change(const double* deck, Index deck_stride, const double* before, Index before_stride,
                            Index n_rows, Index n_cols, double* change2, double* norm2);

struct ForceResidualNorms {
  double residual2 = 0.0;  // sum of (target - input)^2
  double dynamic2 = 0.0;   // sum of (forces - static)^2
};

// residual = target - input over n_rows x row_length values (row-major), and the two sums;
// static_forces (row_length) is subtracted from every row of forces.  residual may alias target
// or input.
ForceResidualNorms force_residual(const double* target, const double* input, const double* forces,
                                  const double* static_forces, double* residual, Index n_rows, Index row_length);

// Per deck channel (row_length a multiple of deck_channels) sum (deck - before)^2 and sum deck^2
// over n_rows rows; before may be null (zero).
struct DeckChangeNorms {
  double change2[deck_channels] = {}, norm2[deck_channels] = {};
};
DeckChangeNorms deck_change(const double* deck, const double* before, Index n_rows, Index row_length);

// out = sum_j coefficients[j] rows[j] over n_rows rows of n values (row-major), and returns the
// sum of (out - rows[reference_row])^2: the IQN-ILS update and the size of its correction in one
// sweep.
double combine_rows(const double* rows, Index n_rows, Index n, const double* coefficients, Index reference_row,
                    double* out);

// The sums of one vehicle's pass, taken while it runs: views of this vehicle's columns in the
// whole-train arrays (vehicle::ConstStridedMap).
class InterfaceSweep final : public vehicle::PassObserver {
 public:
  // deck_change: sum the deck blocks the pass sees (against deck_before, 0 rows: zero);
  // force_input with rows: write residual = forces - force_input and sum it and forces - static_forces.
  InterfaceSweep(bool deck_change, vehicle::ConstStridedMap deck_before, vehicle::ConstStridedMap force_input,
                 vehicle::StridedMap residual, Vector static_forces);
  void observe(Index first_step, const Eigen::Ref<const RowMatrix>& forces,
               const Eigen::Ref<const RowMatrix>& deck) override;

  double residual2() const;
  double dynamic2() const;
  DeckChangeNorms deck_sums() const;  // per deck channel

 private:
  bool deck_change_;
  vehicle::ConstStridedMap deck_before_, force_input_;
  vehicle::StridedMap residual_;
  Vector static_forces_;
  // per-column accumulators (independent sums: vectorised, summed at the end)
  std::vector<double> residual2_, dynamic2_, change2_, norm2_;
};

// A train pass over whole-train arrays for the ISI, read and written in place (all C-ordered
// [n_samples][n_wheelsets][channels]): vehicle k on the wheelsets first_wheelset[k] onwards, its
// excitation irregularity + deck (null: none), its wheel forces into forces; with deck_change the
// deck sums against deck_before (null: zero), with force_input the residual forces - force_input
// into residual and its sums (static_forces [n_wheelsets][4]).  Per vehicle its sums (zero when
// none asked) and its response (forces written to the array instead).
struct TrainPassArrays {
  Index n_samples = 0, n_wheelsets = 0;
  const double* irregularity = nullptr;
  const double* deck = nullptr;
  double* forces = nullptr;
  bool deck_change = false;
  const double* deck_before = nullptr;
  const double* force_input = nullptr;
  double* residual = nullptr;
  const double* static_forces = nullptr;
};

struct TrainPassSums {
  double residual2 = 0.0, dynamic2 = 0.0;
  DeckChangeNorms deck;
  bool taken = false;  // sums were asked for this pass
};

std::vector<vehicle::VehicleResponse> run_train_pass(const std::vector<const vehicle::VehicleIntegrator*>& vehicles,
                                                     const std::vector<Index>& first_wheelset,
                                                     const TrainPassArrays& arrays,
                                                     const std::vector<vehicle::PassOptions>& options, int n_threads,
                                                     std::vector<TrainPassSums>& sums);

}  // namespace trainbridge::coupling
