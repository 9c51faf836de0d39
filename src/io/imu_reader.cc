#include "memsgins/io/imu_reader.h"

#include <algorithm>

namespace memsgins::io {

void ReadAllImu(ImuReader& reader, imu::ImuSeries* out) {
  imu::ImuSample s;
  if (!reader.Next(&s)) return;
  // Reserved from the first record's length (a window may need fewer).
  out->reserve(out->size() +
               std::min<std::size_t>(reader.EstimatedRecords(), std::size_t{1} << 28));
  out->push_back(s);
  while (reader.Next(&s)) out->push_back(s);
}

ImuReaderSource::ImuReaderSource(ImuReaderFactory open, const imu::ImuSpan& span)
    : open_(std::move(open)), span_(span) {}

ImuReaderSource::~ImuReaderSource() = default;

void ImuReaderSource::Rewind() { reader_ = open_(); }

bool ImuReaderSource::Next(imu::ImuSample* sample) {
  if (!reader_) Rewind();
  return reader_->Next(sample);
}

}  // namespace memsgins::io
