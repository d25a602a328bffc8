#pragma once
// Long jobs over many inputs: folders and numbered patterns as inputs, all cores in input order,
// a progress line, and a clean stop on Ctrl-C.

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace fieldline::cli {

/// The image files behind the command line's inputs, in order: a file as given; a folder's image
/// files (recognised by their first bytes) in name order, other files skipped and counted; a
/// numbered pattern (frames/%05d.png, printf style) from its first existing number in 0..4 on
/// while the files exist.
struct ExpandedInputs {
  std::vector<std::string> files;
  std::vector<std::string> notes;  ///< one-line remarks ("DIR: 3 files that are not images skipped")
};
/// Throws ConfigError (a usage error) for a pattern without frames or a folder without images. Paths
/// that do not exist stay in the list: reading them fails like any unreadable image.
ExpandedInputs expand_inputs(const std::vector<std::string>& arguments);

/// SIGINT and SIGTERM set a flag that long jobs poll between frames (the default handlers, which
/// end the process at once, are restored by the second signal).
void install_interrupt_handlers();
bool interrupted();
/// For tests: clears the flag.
void reset_interrupted();

/// The number of worker threads for `-j N`: N, or every core for 0.
int worker_count(int requested);

/// "done/total, rate, time left" on one line of stderr, redrawn at most 5 times a second, only when
/// stderr is a terminal and not `quiet`; erased when done.
class Progress {
 public:
  Progress(std::string label, std::size_t total, bool quiet);
  ~Progress();
  void advance();

 private:
  void draw(bool final);
  std::string label_;
  std::size_t total_, done_ = 0;
  bool enabled_;
  double start_, last_draw_ = -1;
};

/// Runs `work(state, i)` for i in [0, count) on `threads` threads, each with its own `State` from
/// `make_state()`, and hands each result to `emit(i, result)` on the calling thread in index
/// order, so the output is the same for any thread count. At most 4 results per thread wait to be
/// emitted (memory stays flat over any number of inputs). `emit` returns false to stop, and an
/// interruption stops the workers before their next input: the results before the first
/// missing one are still emitted. Returns how many were emitted. `work` must not throw; an
/// exception from `emit` stops the workers and is rethrown once they are joined.
template <typename MakeState, typename Work, typename Emit>
std::size_t run_in_order(std::size_t count, int threads, MakeState make_state, Work work, Emit emit) {
  using State = decltype(make_state());
  using Result = decltype(work(std::declval<State&>(), std::size_t{0}));
  if (threads <= 1 || count <= 1) {
    State state = make_state();
    std::size_t emitted = 0;
    for (std::size_t i = 0; i < count && !interrupted(); ++i, ++emitted) {
      if (!emit(i, work(state, i))) return emitted + 1;
    }
    return emitted;
  }
  const std::size_t window = 4 * static_cast<std::size_t>(threads);
  std::mutex mutex;
  std::condition_variable changed;
  std::map<std::size_t, Result> ready;
  std::size_t next_input = 0, next_emit = 0;
  int running = threads;
  bool stop = false;
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([&] {
      State state = make_state();
      for (;;) {
        std::size_t i;
        {
          std::unique_lock<std::mutex> lock(mutex);
          changed.wait(lock,
                       [&] { return stop || interrupted() || next_input >= count || next_input < next_emit + window; });
          if (stop || interrupted() || next_input >= count) break;
          i = next_input++;
        }
        Result result = work(state, i);
        std::lock_guard<std::mutex> lock(mutex);
        ready.emplace(i, std::move(result));
        changed.notify_all();
      }
      std::lock_guard<std::mutex> lock(mutex);
      --running;
      changed.notify_all();
    });
  }
  std::size_t emitted = 0;
  std::exception_ptr emit_error;
  for (;;) {
    std::unique_lock<std::mutex> lock(mutex);
    changed.wait(lock, [&] { return ready.count(next_emit) > 0 || running == 0; });
    const auto found = ready.find(next_emit);
    if (found == ready.end()) break;  // every worker is done and the next result never came
    Result result = std::move(found->second);
    ready.erase(found);
    ++next_emit;
    changed.notify_all();
    lock.unlock();
    ++emitted;
    bool go_on = false;
    try {
      go_on = emit(next_emit - 1, std::move(result));
    } catch (...) {
      // The workers are stopped and joined first: a thread still running at unwinding would end
      // the process.
      emit_error = std::current_exception();
    }
    if (!go_on) {
      std::lock_guard<std::mutex> stop_lock(mutex);
      stop = true;
      changed.notify_all();
      break;
    }
  }
  for (std::thread& worker : workers) worker.join();
  if (emit_error) std::rethrow_exception(emit_error);
  return emitted;
}

}  // namespace fieldline::cli
