// A sequence of IMU records that can be read again from the start: the estimators take their
// IMU through this, so a mission is either held in memory (ImuSeriesSource) or read from its
// file once per pass (pipeline/stream.h), and nothing at the IMU rate has to stay in memory.
#pragma once
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "memsgins/imu/imu_sample.h"

namespace memsgins::imu {

// What a source knows before it is read: its first and last record times and record count.
struct ImuSpan {
  double first_t_s = 0.0;
  double last_t_s = 0.0;
  std::size_t count = 0;
};

class ImuSource {
 public:
  virtual ~ImuSource() = default;
  // Back to the first record.
  virtual void Rewind() = 0;
  // The next record, or false at the end. A source read from a file throws memsgins::Error
  // (InputError naming the file and line) on a bad record.
  virtual bool Next(ImuSample* sample) = 0;
  virtual ImuSpan Span() const = 0;
  // The whole series when it is held in memory (random access), else nullptr.
  virtual const ImuSeries* Series() const { return nullptr; }
};

// A series in memory (not copied: it must outlive the source).
class ImuSeriesSource final : public ImuSource {
 public:
  explicit ImuSeriesSource(const ImuSeries& series) : series_(series) {}
  void Rewind() override { next_ = 0; }
  bool Next(ImuSample* sample) override {
    if (next_ >= series_.size()) return false;
    *sample = series_[next_++];
    return true;
  }
  ImuSpan Span() const override {
    ImuSpan s;
    s.count = series_.size();
    if (!series_.empty()) {
      s.first_t_s = series_.front().t_s;
      s.last_t_s = series_.back().t_s;
    }
    return s;
  }
  const ImuSeries* Series() const override { return &series_; }

 private:
  const ImuSeries& series_;
  std::size_t next_ = 0;
};

// Reads another source ahead in a second thread, a chunk of records at a time (at most two
// chunks waiting), so that parsing a file overlaps the estimator's work on a second core. The
// records and their order are those of the inner source; an exception the inner source
// throws (a bad line) is thrown again by Next at the record where it happened.
class PrefetchingSource final : public ImuSource {
 public:
  explicit PrefetchingSource(std::unique_ptr<ImuSource> inner,
                             std::size_t chunk_records = std::size_t{1} << 14);
  ~PrefetchingSource() override;
  PrefetchingSource(const PrefetchingSource&) = delete;
  PrefetchingSource& operator=(const PrefetchingSource&) = delete;
  void Rewind() override;
  bool Next(ImuSample* sample) override;
  ImuSpan Span() const override { return inner_->Span(); }
  const ImuSeries* Series() const override { return inner_->Series(); }

 private:
  struct Chunk {
    ImuSeries records;
    bool last = false;            // nothing after this chunk
    std::exception_ptr error;     // thrown after the chunk's records
  };
  void Stop();
  void Produce();

  std::unique_ptr<ImuSource> inner_;
  std::size_t chunk_records_;
  std::thread thread_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Chunk> ready_;
  bool stop_ = false;
  bool started_ = false;
  Chunk current_;
  std::size_t next_ = 0;
  bool done_ = false;
};

}  // namespace memsgins::imu
