#pragma once
/// The small interface between `wsmoe sweep` (sweep.cpp) and the way its cells are run: one
/// process in cell order (sweep.cpp), or the ranks of an mpirun launch (sweep_mpi.cpp, built with
/// WSMOE_MPI). Both run the same job, so their files are the same.
#include <string>

#include "experiment/outputs.hpp"
#include "experiment/sweep.hpp"

namespace wsmoe::cli {

/// One computed cell as the writer receives it: its sweep.csv row and (finished) its output files.
struct CellReport {
  SweepRow row;
  OutputFiles files;
};

/// A sweep as the executors see it. prepare() and compute() run on every process; accept(),
/// progress() and finish() only on the writer (the single process, or rank 0).
class SweepJob {
 public:
  virtual ~SweepJob() = default;
  /// Reads and checks the inputs; returns 0, or the exit status with `error` set to the message.
  virtual int prepare(std::string& error) = 0;
  [[nodiscard]] virtual int cell_count() const = 0;
  /// Runs cell `index` (0-based); a cell that fails is a failed row, not an exception.
  virtual CellReport compute(int index) = 0;
  /// Records a computed cell (its files, then sweep.csv so far), in completion order.
  virtual void accept(const CellReport& report) = 0;
  /// How far the sweep got, for abort messages ("3 of 8 cells done; written to out/sweep.csv").
  [[nodiscard]] virtual std::string progress() const = 0;
  /// Prints the best cells; returns the exit status.
  virtual int finish() = 0;
};

/// Runs `job` across the ranks of the mpirun launch this process belongs to: rank 0 hands out
/// cells one at a time to whichever rank asks (itself included), accepts every report and
/// finishes. Returns the exit status (sweep_mpi.cpp).
int run_sweep_mpi(SweepJob& job);

}  // namespace wsmoe::cli
