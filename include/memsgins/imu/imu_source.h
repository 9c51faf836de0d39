// A sequence of IMU records that can be read again from the start: the estimators take their
// IMU through this, so a mission is either held in memory (ImuSeriesSource) or read from its
// file once per pass (pipeline/stream.h), and nothing at the IMU rate has to stay in memory.
#pragma once
#include <cstddef>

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

}  // namespace memsgins::imu
