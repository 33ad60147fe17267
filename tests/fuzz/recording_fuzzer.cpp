// Recording files (anchoring/recording_reader.hpp): the bytes are a
// recording.jsonl, read to its end line by line. Referenced clouds do not
// exist, which the reader reports as a RecordingError.
#include "anchoring/recording_reader.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto dir = fuzz::scratch_directory() / "recording";
  std::filesystem::create_directories(dir);
  fuzz::write_file(dir / "recording.jsonl", data, size);
  try {
    anchoring::RecordingReader reader(dir);
    while (reader.next()) {}
  } catch (const anchoring::RecordingError&) {}
  return 0;
}
