#include "trainbridge/coupling/isi_interface.hpp"

#include <algorithm>
#include <vector>

#include "trainbridge/common/errors.hpp"

namespace trainbridge::coupling {

// Plain loops over contiguous rows: Eigen's per-row expressions of 16-36 values cost more than
// the arithmetic.  One accumulator per column: independent sums that the compiler vectorises.
void accumulate_force_residual(const double* target, Index target_stride, const double* input, Index input_stride,
                               const double* forces, Index forces_stride, const double* static_forces,
                               double* residual, Index residual_stride, Index n_rows, Index n_cols,
                               double* residual2, double* dynamic2) {
  for (Index i = 0; i < n_rows; ++i) {
    const double* t = target + i * target_stride;
    const double* x = input + i * input_stride;
    const double* f = forces + i * forces_stride;
    double* r = residual + i * residual_stride;
    for (Index j = 0; j < n_cols; ++j) {
      const double ri = t[j] - x[j], di = f[j] - static_forces[j];
      r[j] = ri;
      residual2[j] += ri * ri;
      dynamic2[j] += di * di;
    }
  }
}

void accumulate_deck_change(const double* deck, Index deck_stride, const double* before, Index before_stride,
                            Index n_rows, Index n_cols, double* change2, double* norm2) {
  for (Index i = 0; i < n_rows; ++i) {
    const double* d = deck + i * deck_stride;
    const double* b = before ? before + i * before_stride : nullptr;
    for (Index j = 0; j < n_cols; ++j) {
      const double c = b ? d[j] - b[j] : d[j];
      norm2[j] += d[j] * d[j];
      change2[j] += c * c;
    }
  }
}

ForceResidualNorms force_residual(const double* target, const double* input, const double* forces,
                                  const double* static_forces, double* residual, Index n_rows, Index row_length) {
  std::vector<double> r2(static_cast<std::size_t>(row_length), 0.0), d2(static_cast<std::size_t>(row_length), 0.0);
  accumulate_force_residual(target, row_length, input, row_length, forces, row_length, static_forces, residual,
                            row_length, n_rows, row_length, r2.data(), d2.data());
  ForceResidualNorms out;
  for (Index j = 0; j < row_length; ++j) {
    out.residual2 += r2[static_cast<std::size_t>(j)];
    out.dynamic2 += d2[static_cast<std::size_t>(j)];
  }
  return out;
}

DeckChangeNorms deck_change(const double* deck, const double* before, Index n_rows, Index row_length) {
  TB_CHECK_ARG(row_length % deck_channels == 0, "deck_change: rows of ", row_length, " values are not ",
               deck_channels, " channels per contact");
  std::vector<double> c2(static_cast<std::size_t>(row_length), 0.0), n2(c2);
  accumulate_deck_change(deck, row_length, before, row_length, n_rows, row_length, c2.data(), n2.data());
  DeckChangeNorms out;
  for (Index j = 0; j < row_length; ++j) {
    out.change2[j % deck_channels] += c2[static_cast<std::size_t>(j)];
    out.norm2[j % deck_channels] += n2[static_cast<std::size_t>(j)];
  }
  return out;
}

double combine_rows(const double* rows, Index n_rows, Index n, const double* coefficients, Index reference_row,
                    double* out) {
  // Blocks of the columns, so that each row's block is streamed once and out stays in cache.
  constexpr Index block = 2048;
  double change2 = 0.0;
  for (Index b0 = 0; b0 < n; b0 += block) {
    const Index len = std::min(block, n - b0);
    double* o = out + b0;
    for (Index i = 0; i < len; ++i) o[i] = 0.0;
    for (Index j = 0; j < n_rows; ++j) {
      const double c = coefficients[j];
      const double* r = rows + j * n + b0;
      for (Index i = 0; i < len; ++i) o[i] += c * r[i];
    }
    const double* ref = rows + reference_row * n + b0;
    for (Index i = 0; i < len; ++i) {
      const double d = o[i] - ref[i];
      change2 += d * d;
    }
  }
  return change2;
}

std::vector<vehicle::VehicleResponse> run_train_pass(const std::vector<const vehicle::VehicleIntegrator*>& vehicles,
                                                     const std::vector<Index>& first_wheelset,
                                                     const TrainPassArrays& a,
                                                     const std::vector<vehicle::PassOptions>& options, int n_threads) {
  using vehicle::ConstStridedMap;
  using vehicle::StridedMap;
  const std::size_t n = vehicles.size();
  TB_CHECK_SIZE("train pass: first_wheelset (one per vehicle)", n, first_wheelset.size());
  TB_CHECK_SIZE("train pass: options (one per vehicle)", n, options.size());
  TB_CHECK_ARG(a.irregularity && a.forces, "train pass: the irregularity and the force array are required");
  const Index ns = a.n_samples, nw = a.n_wheelsets;
  const Eigen::OuterStride<> e_stride(deck_channels * nw), f_stride(force_channels * nw);
  std::vector<vehicle::TrainJob> jobs(n);
  for (std::size_t k = 0; k < n; ++k) {
    TB_CHECK_ARG(vehicles[k] != nullptr, "train pass: vehicle ", k, " has no integrator");
    const vehicle::VehicleModel& model = vehicles[k]->model();
    const Index w0 = first_wheelset[k], nwk = model.n_wheelsets();
    TB_CHECK_ARG(w0 >= 0 && w0 + nwk <= nw, "train pass: vehicle ", k, " ('", model.name(), "') has wheelsets ", w0,
                 "..", w0 + nwk - 1, " outside 0..", nw - 1);
    vehicle::TrainJob& job = jobs[k];
    job.integrator = vehicles[k];
    const auto excitation_view = [&](const double* p) {
      return ConstStridedMap(p + deck_channels * w0, ns, deck_channels * nwk, e_stride);
    };
    new (&job.excitation) ConstStridedMap(excitation_view(a.irregularity));
    if (a.deck) new (&job.deck) ConstStridedMap(excitation_view(a.deck));
    new (&job.forces) StridedMap(a.forces + force_channels * w0, ns, force_channels * nwk, f_stride);
    job.options = options[k];
  }
  std::vector<vehicle::VehicleResponse> results = vehicle::run_train(jobs, n_threads);
  return results;
}

}  // namespace trainbridge::coupling
