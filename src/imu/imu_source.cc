#include "memsgins/imu/imu_source.h"

#include <algorithm>
#include <utility>

namespace memsgins::imu {

PrefetchingSource::PrefetchingSource(std::unique_ptr<ImuSource> inner, std::size_t chunk_records)
    : inner_(std::move(inner)), chunk_records_(std::max<std::size_t>(1, chunk_records)) {}

PrefetchingSource::~PrefetchingSource() { Stop(); }

void PrefetchingSource::Stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  changed_.notify_all();
  thread_.join();
}

void PrefetchingSource::Rewind() {
  Stop();
  ready_.clear();
  current_ = Chunk{};
  next_ = 0;
  done_ = false;
  stop_ = false;
  started_ = true;
  thread_ = std::thread([this] { Produce(); });
}

void PrefetchingSource::Produce() {
  bool rewound = false;
  for (;;) {
    Chunk c;
    c.records.reserve(chunk_records_);
    try {
      if (!rewound) {
        inner_->Rewind();
        rewound = true;
      }
      ImuSample s;
      while (c.records.size() < chunk_records_) {
        if (!inner_->Next(&s)) {
          c.last = true;
          break;
        }
        c.records.push_back(s);
      }
    } catch (...) {
      c.error = std::current_exception();
      c.last = true;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return stop_ || ready_.size() < 2; });
    if (stop_) return;
    const bool last = c.last;
    ready_.push_back(std::move(c));
    lock.unlock();
    changed_.notify_all();
    if (last) return;
  }
}

bool PrefetchingSource::Next(ImuSample* sample) {
  if (!started_) Rewind();
  while (next_ >= current_.records.size()) {
    if (current_.error) std::rethrow_exception(std::exchange(current_.error, nullptr));
    if (done_ || current_.last) {
      done_ = true;
      return false;
    }
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !ready_.empty(); });
    current_ = std::move(ready_.front());
    ready_.pop_front();
    lock.unlock();
    changed_.notify_all();
    next_ = 0;
  }
  *sample = current_.records[next_++];
  return true;
}

}  // namespace memsgins::imu
