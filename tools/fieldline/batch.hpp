#pragma once
// Long jobs over many inputs: folders and numbered patterns as inputs, all cores in input order,
// a progress line, and a clean stop on Ctrl-C.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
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
  /// More work found on the way (a video's frame count, known once it is open).
  void extend(std::size_t more) { total_ += more; }

 private:
  void draw(bool final);
  std::string label_;
  std::size_t total_, done_ = 0;
  bool enabled_;
  double start_, last_draw_ = -1;
};

/// Buffers that results carry from run_in_order's workers to `emit`, handed back once emitted, so
/// that each frame reuses a buffer (its capacity kept) instead of allocating one: as many are ever
/// made as results are in flight (about 4 per thread). Thread-safe.
template <typename Buffer>
class BufferPool {
 public:
  /// A buffer given back earlier, or a new one.
  Buffer take() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (spare_.empty()) return Buffer();
    Buffer buffer = std::move(spare_.back());
    spare_.pop_back();
    return buffer;
  }
  void give(Buffer&& buffer) {
    std::lock_guard<std::mutex> lock(mutex_);
    spare_.push_back(std::move(buffer));
  }

 private:
  std::mutex mutex_;
  std::vector<Buffer> spare_;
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

/// Like run_in_order, for inputs that come one after another from `next(item)` (a video's frames,
/// decoded on the calling thread; false = no more): `work(state, item)` runs on `threads` threads
/// and `emit(result)` on the calling thread in the order of the items. At most 4 items per thread
/// are decoded ahead, and their `Item`s are recycled (`next` refills one that `work` is done with,
/// so that buffers are reused). An interruption stops decoding; the items already taken are finished
/// and emitted. Returns how many were emitted. `work` and `next` must not throw.
template <typename Item, typename Next, typename MakeState, typename Work, typename Emit>
std::size_t run_stream_in_order(int threads, Next next, MakeState make_state, Work work, Emit emit) {
  using State = decltype(make_state());
  using Result = decltype(work(std::declval<State&>(), std::declval<Item&>()));
  std::size_t emitted = 0;
  if (threads <= 1) {
    State state = make_state();
    Item item;
    while (!interrupted() && next(item)) {
      ++emitted;
      if (!emit(work(state, item))) break;
    }
    return emitted;
  }
  const std::size_t window = 4 * static_cast<std::size_t>(threads);
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<std::pair<std::size_t, Item>> queue;  // decoded, waiting for a worker
  std::vector<Item> spare;                         // done with, to be refilled
  std::map<std::size_t, Result> ready;
  std::size_t produced = 0;
  bool no_more = false, stop = false;
  std::vector<std::thread> workers;
  for (int t = 0; t < threads; ++t) {
    workers.emplace_back([&] {
      State state = make_state();
      for (;;) {
        std::pair<std::size_t, Item> job;
        {
          std::unique_lock<std::mutex> lock(mutex);
          changed.wait(lock, [&] { return stop || !queue.empty() || no_more; });
          if (stop || queue.empty()) break;
          job = std::move(queue.front());
          queue.pop_front();
        }
        Result result = work(state, job.second);
        std::lock_guard<std::mutex> lock(mutex);
        ready.emplace(job.first, std::move(result));
        spare.push_back(std::move(job.second));
        changed.notify_all();
      }
    });
  }
  std::unique_lock<std::mutex> lock(mutex);
  for (;;) {
    if (const auto found = ready.find(emitted); found != ready.end()) {
      Result result = std::move(found->second);
      ready.erase(found);
      lock.unlock();
      const bool go_on = emit(std::move(result));
      lock.lock();
      ++emitted;
      if (!go_on) break;
      continue;
    }
    if (no_more && emitted == produced) break;
    if (!no_more && interrupted()) {
      // Stop after the frames under way: the waiting ones are dropped, never half written.
      no_more = true;
      produced -= queue.size();
      queue.clear();
      changed.notify_all();
      continue;
    }
    if (!no_more && produced - emitted < window) {
      Item item;
      if (!spare.empty()) {
        item = std::move(spare.back());
        spare.pop_back();
      }
      lock.unlock();
      const bool got = next(item);
      lock.lock();
      if (got) {
        queue.emplace_back(produced++, std::move(item));
      } else {
        no_more = true;
      }
      changed.notify_all();
      continue;
    }
    // Waiting for a result; polled, because a signal handler cannot notify the condition variable.
    changed.wait_for(lock, std::chrono::milliseconds(50));
  }
  stop = true;
  changed.notify_all();
  lock.unlock();
  for (std::thread& worker : workers) worker.join();
  return emitted;
}

}  // namespace fieldline::cli
