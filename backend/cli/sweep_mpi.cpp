// wsmoe sweep under mpirun: dynamic hand-out of cells across ranks, rank 0 the only writer.
//
// Protocol (MPI_COMM_WORLD, rank 0 the coordinator):
//   every rank  prepare(); MPI_Allreduce of the exit status and the cell count, so that bad input
//               stops every rank with one message (rank 0's, or the failing rank's)
//   rank r > 0  → 0 kReady; then until kStop: ← 0 kWork(index), compute, → 0 kResult(report)
//   rank 0      its main thread only talks MPI (MPI_THREAD_FUNNELED): it answers each kReady or
//               kResult with the next cell or kStop and accepts every report; a second thread
//               computes cells from the same counter, so rank 0 computes too and -np 1 works
// Cells go to whichever rank asks next, so a slow cell never holds the others back. Reports are
// accepted (written) as they arrive; sweep.csv orders them by cell, so the files do not depend on
// the number of ranks or on which rank ran which cell.
//
// Losing a rank: Open MPI's runtime stops the whole job when a process dies (mpirun names that
// rank): SIGCONT to every other process, SIGTERM a second later, SIGKILL a second after that — or
// as soon as one of them exits after the SIGTERM, which cuts mpirun's wait short. So every rank
// blocks SIGTERM (the workers end at the SIGKILL) and only rank 0 acts on it: it finishes writing
// the cell it may be writing, prints how many cells are done — complete on disk, each file written
// atomically, sweep.csv listing them — and which rank was running which cell, and exits, which lets
// the runtime kill the rest. An MPI call that fails (MPI_ERRORS_RETURN) aborts the sweep with a
// message naming the rank it talked to.
#include <mpi.h>
#include <pthread.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <climits>
#include <csignal>
#include <cstdlib>
#include <cstdint>
#include <cstring>
#include <deque>
#include <exception>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "cli/input.hpp"
#include "cli/sweep_job.hpp"

namespace wsmoe::cli {
namespace {

constexpr int kReady = 1, kResult = 2, kWork = 3, kStop = 4;
constexpr auto kPollInterval = std::chrono::milliseconds(2);

// ---- reports on the wire ------------------------------------------------------------
// Length-prefixed strings in the sending binary's byte order (every rank runs the same binary).

void put(std::string& out, const std::string& text) {
  const std::uint64_t size = text.size();
  out.append(reinterpret_cast<const char*>(&size), sizeof size);
  out += text;
}

std::string take(const std::string& in, std::size_t& at) {
  std::uint64_t size = 0;
  if (in.size() - at < sizeof size) throw std::runtime_error("truncated sweep report");
  std::memcpy(&size, in.data() + at, sizeof size);
  at += sizeof size;
  if (in.size() - at < size) throw std::runtime_error("truncated sweep report");
  std::string text = in.substr(at, size);
  at += size;
  return text;
}

std::string encode(const CellReport& report) {
  std::string out;
  put(out, sweep_row_to_json(report.row).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  put(out, std::to_string(report.files.size()));
  for (const auto& [name, contents] : report.files) {
    put(out, name);
    put(out, contents);
  }
  return out;
}

CellReport decode(const std::string& in) {
  std::size_t at = 0;
  CellReport report;
  report.row = sweep_row_from_json(nlohmann::json::parse(take(in, at)));
  const std::size_t files = std::stoul(take(in, at));
  for (std::size_t f = 0; f < files; ++f) {
    std::string name = take(in, at);
    report.files.emplace_back(std::move(name), take(in, at));
  }
  return report;
}

// ---- what rank 0 prints when the runtime stops it --------------------------------------
// SIGTERM is blocked in every thread of every rank (MPI's own included: it is blocked before
// MPI_Init); on rank 0 a thread of its own waits for it, takes the note's lock — so that a cell
// being written is finished first and the note matches the disk — prints the note and exits.
// The runtime's SIGKILL follows within a second, so once the SIGTERM is in, no other thread takes
// the note again (writing the next cell, and the next, would starve the note thread: std::mutex is
// not fair). A worker dying of the SIGTERM would end mpirun's grace period at once and have rank 0
// killed mid-note (seen in tests/cli/test_sweep.cpp), so workers leave it blocked and wait for the SIGKILL.

class AbortNote {
 public:
  /// Holds the note: while held, a SIGTERM waits. After a SIGTERM it never returns (the process ends).
  [[nodiscard]] std::unique_lock<std::mutex> hold() {
    std::unique_lock lock(mutex_);
    if (stopping_) {
      lock.unlock();
      for (;;) std::this_thread::sleep_for(std::chrono::hours(1));
    }
    return lock;
  }
  /// Replaces the text; call while holding the note.
  void set(std::string text) { text_ = std::move(text); }

  /// Starts the thread that prints the note and exits on SIGTERM.
  void watch_sigterm() {
    std::thread([this] {
      sigset_t signals;
      sigemptyset(&signals);
      sigaddset(&signals, SIGTERM);
      int signal = 0;
      sigwait(&signals, &signal);
      stopping_ = true;
      const std::lock_guard lock(mutex_);
      std::cerr << text_ << std::flush;
      std::_Exit(1);
    }).detach();
  }

 private:
  std::mutex mutex_;
  std::atomic<bool> stopping_{false};
  std::string text_;
};

/// Blocks SIGTERM in the calling thread; threads started later inherit it.
void block_sigterm() {
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
}

std::string mpi_error_text(int code) {
  std::array<char, MPI_MAX_ERROR_STRING> text{};
  int length = 0;
  MPI_Error_string(code, text.data(), &length);
  return std::string(text.data(), static_cast<std::size_t>(length));
}

/// The coordinator: rank 0's main thread.
class Coordinator {
 public:
  Coordinator(SweepJob& job, int ranks, AbortNote& note)
      : job_(job), count_(job.cell_count()), active_(ranks - 1), note_(note) {}

  int run() {
    std::thread computer([this] { compute_locally(); });
    try {
      coordinate();
    } catch (const std::exception& e) {
      std::cerr << "error: sweep aborted: " << e.what() << "; " << job_.progress() << "\n";
      MPI_Abort(MPI_COMM_WORLD, 1);
    }
    computer.join();
    return job_.finish();
  }

 private:
  void compute_locally() {
    try {
      for (int index = next_.fetch_add(1); index < count_; index = next_.fetch_add(1)) {
        local_index_ = index;
        CellReport report = job_.compute(index);
        const std::lock_guard lock(mutex_);
        local_.push_back(std::move(report));
        local_index_ = -1;
      }
    } catch (...) {
      const std::lock_guard lock(mutex_);
      local_error_ = std::current_exception();
    }
  }

  void coordinate() {
    {
      const auto lock = note_.hold();
      update_note();
    }
    while (accepted_ < count_ || active_ > 0) {
      accept_local();
      int flag = 0;
      MPI_Status status;
      check(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status), -1);
      if (flag == 0) {
        std::this_thread::sleep_for(kPollInterval);
        continue;
      }
      const int source = status.MPI_SOURCE;
      int bytes = 0;
      MPI_Get_count(&status, MPI_BYTE, &bytes);
      std::string message(static_cast<std::size_t>(bytes), '\0');
      check(MPI_Recv(message.data(), bytes, MPI_BYTE, source, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE), source);
      if (status.MPI_TAG == kResult) {
        working_.erase(source);
        accept(decode(message));
      }
      const int index = next_.fetch_add(1);
      const auto lock = note_.hold();
      if (index < count_) {
        check(MPI_Send(&index, 1, MPI_INT, source, kWork, MPI_COMM_WORLD), source);
        working_[source] = index;
      } else {
        check(MPI_Send(nullptr, 0, MPI_BYTE, source, kStop, MPI_COMM_WORLD), source);
        --active_;
      }
      update_note();
    }
  }

  void accept_local() {
    std::deque<CellReport> reports;
    {
      const std::lock_guard lock(mutex_);
      if (local_error_) std::rethrow_exception(local_error_);
      reports.swap(local_);
    }
    for (const CellReport& report : reports) accept(report);
  }

  void accept(const CellReport& report) {
    const auto lock = note_.hold();
    job_.accept(report);
    ++accepted_;
    update_note();
  }

  /// Aborts the sweep when an MPI call with `peer` (-1: any rank) failed.
  void check(int code, int peer) const {
    if (code == MPI_SUCCESS) return;
    std::string who = peer < 0 ? std::string("a rank") : "rank " + std::to_string(peer);
    if (const auto it = working_.find(peer); it != working_.end())
      who += " (running " + cell_directory(it->second + 1) + ")";
    throw std::runtime_error("lost " + who + ": " + mpi_error_text(code));
  }

  /// Call while holding the note.
  void update_note() {
    std::string text = "\nwsmoe sweep: aborted: the MPI runtime stopped the job, as it does when a rank is lost "
                       "(mpirun's message names that rank); " + job_.progress();
    std::vector<std::pair<int, int>> running(working_.begin(), working_.end());
    if (const int local = local_index_; local >= 0 && local < count_) running.emplace(running.begin(), 0, local);
    const char* separator = "; cells that were running: ";
    for (const auto& [rank, index] : running) {
      text.append(separator).append(cell_directory(index + 1)).append(" on rank ").append(std::to_string(rank));
      separator = ", ";
    }
    text.append("\n");
    note_.set(std::move(text));
  }

  SweepJob& job_;
  const int count_;
  int active_;  ///< ranks > 0 not yet sent kStop
  int accepted_ = 0;
  std::atomic<int> next_{0};
  AbortNote& note_;
  std::map<int, int> working_;  ///< rank > 0 → cell index it is running
  std::atomic<int> local_index_{-1};  ///< the cell rank 0 is running
  std::mutex mutex_;
  std::deque<CellReport> local_;  ///< rank 0's computed cells, not yet accepted
  std::exception_ptr local_error_;
};

/// A rank > 0: asks for cells until told to stop.
int work(SweepJob& job, int rank) {
  auto fail = [rank](const std::string& why) {
    std::cerr << "error: rank " << rank << ": " << why << "\n";
    MPI_Abort(MPI_COMM_WORLD, 1);
  };
  auto check = [&fail](int code) {
    if (code != MPI_SUCCESS) fail("lost the coordinator (rank 0): " + mpi_error_text(code));
  };
  try {
    check(MPI_Send(nullptr, 0, MPI_BYTE, 0, kReady, MPI_COMM_WORLD));
    for (;;) {
      MPI_Status status;
      check(MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &status));
      int index = 0;
      check(MPI_Recv(&index, status.MPI_TAG == kWork ? 1 : 0, MPI_INT, 0, status.MPI_TAG, MPI_COMM_WORLD,
                     MPI_STATUS_IGNORE));
      if (status.MPI_TAG == kStop) return 0;
      const std::string message = encode(job.compute(index));
      if (message.size() > static_cast<std::size_t>(INT_MAX))
        fail(cell_directory(index + 1) + "'s files exceed what one MPI message carries (2 GiB)");
      check(MPI_Send(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, kResult, MPI_COMM_WORLD));
    }
  } catch (const std::exception& e) {
    fail(e.what());
  }
  return 1;
}

/// MPI_Init_thread … MPI_Finalize around the sweep.
class MpiSession {
 public:
  MpiSession() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
  }
  ~MpiSession() { MPI_Finalize(); }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  [[nodiscard]] int rank() const { return rank_; }
  [[nodiscard]] int size() const { return size_; }

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace

int run_sweep_mpi(SweepJob& job) {
  block_sigterm();  // on every rank: see "what rank 0 prints when the runtime stops it"
  const MpiSession mpi;
  static AbortNote note;  // outlives the detached thread that reads it
  if (mpi.rank() == 0) note.watch_sigterm();
  std::string error;
  const int status = job.prepare(error);
  // Every rank must agree on the inputs: the worst status, and the cell count seen everywhere.
  // Bad input prints once: rank 0's message, or else that of each rank that failed.
  std::array<int, 3> local{status, status == 0 ? job.cell_count() : 0, status == 0 ? -job.cell_count() : 0};
  std::array<int, 3> global{};
  MPI_Allreduce(local.data(), global.data(), 3, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  int root_status = status;
  MPI_Bcast(&root_status, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (global[0] != 0) {
    if (mpi.rank() == 0) std::cerr << error;
    else if (status != 0 && root_status == 0) std::cerr << "rank " << mpi.rank() << ": " << error;
    return global[0];
  }
  if (global[1] != -global[2]) {
    if (mpi.rank() == 0)
      std::cerr << "error: the ranks see different sweeps (" << -global[2] << " to " << global[1]
                << " cells): every rank must read the same --config and spec files\n";
    return kBadInput;
  }
  if (mpi.rank() != 0) return work(job, mpi.rank());
  return Coordinator(job, mpi.size(), note).run();
}

}  // namespace wsmoe::cli
