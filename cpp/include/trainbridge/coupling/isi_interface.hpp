#pragma once
// The convergence measure of the inter-system iteration (ISI), defined once: the sums over the
// exchanged whole-run histories that its stop test needs, and the quasi-Newton update, each in one
// pass over memory and without temporaries (the arrays are tens of MB; numpy would make one
// temporary and one pass per operation).
//
// The sums are (per column of a row of channels, summed at the end):
//   force residual   residual = target - input,   sum residual^2,   sum (forces - static)^2
//   deck change      sum (deck - before)^2,       sum deck^2        (per deck channel)
// taken after a vehicle pass over the whole arrays (force_residual, deck_change): measured on an
// ISI run, one contiguous sweep after the pass costs less than the same sums fused into the pass
// per vehicle and block (0.9x the run time, bench/README.md).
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

// A train pass over whole-train arrays, read and written in place (C-ordered
// [n_samples][n_wheelsets][channels]): vehicle k on the wheelsets first_wheelset[k] onwards, its
// excitation irregularity + deck (null: none), its wheel forces into forces; per vehicle its
// response (without the forces, which went to the array).
struct TrainPassArrays {
  Index n_samples = 0, n_wheelsets = 0;
  const double* irregularity = nullptr;
  const double* deck = nullptr;
  double* forces = nullptr;
};

std::vector<vehicle::VehicleResponse> run_train_pass(const std::vector<const vehicle::VehicleIntegrator*>& vehicles,
                                                     const std::vector<Index>& first_wheelset,
                                                     const TrainPassArrays& arrays,
                                                     const std::vector<vehicle::PassOptions>& options, int n_threads);

}  // namespace trainbridge::coupling
