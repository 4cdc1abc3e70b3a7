// Generates the committed seed corpora of the two protocol fuzz targets:
//   IMURIG_WRITE_FUZZ_CORPUS=/path/to/tests/fuzz/corpus ./test_firmware_protocol
//       --gtest_filter='FuzzSeeds.*'   (one command line)
// writes tests/fuzz/corpus/frame_decoder/*.bin and tests/fuzz/corpus/recording_decoder/*.bin.
// Without the variable the generator runs but writes nothing, so it stays compiled and working.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "firmware-protocol/message_codec.hpp"
#include "firmware-protocol/recording_writer.hpp"
#include "tests/firmware-protocol/proto_test_util.hpp"

namespace imurig::fw {
namespace {

using Bytes = std::vector<std::uint8_t>;

struct Seeds {
  std::vector<std::pair<std::string, Bytes>> files;
  void add(std::string name, Bytes bytes) { files.emplace_back(std::move(name), std::move(bytes)); }
  void write(const char* dir_name) const {
    const char* root = std::getenv("IMURIG_WRITE_FUZZ_CORPUS");
    if (root == nullptr) return;
    const std::filesystem::path dir = std::filesystem::path(root) / dir_name;
    std::filesystem::create_directories(dir);
    for (const auto& [name, bytes] : files) {
      std::ofstream out(dir / (name + ".bin"), std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()),
                static_cast<std::streamsize>(bytes.size()));
    }
  }
};

template <class M>
Bytes frame(const M& m, std::uint16_t id = 1) {
  Bytes out(max_encoded_frame_size(M::kMaxPayloadSize));
  out.resize(encode_message(m, id, out));
  EXPECT_FALSE(out.empty());
  return out;
}

Bytes joined(std::initializer_list<Bytes> parts) {
  Bytes v;
  for (const auto& p : parts) v.insert(v.end(), p.begin(), p.end());
  return v;
}

TEST(FuzzSeeds, FrameDecoderCorpus) {
  const RecordingName name = *RecordingName::make("run-001");
  Seeds s;
  s.add("identify_request", frame(IdentifyRequest{}));
  IdentifyResponse id;
  id.sensor = {0xA0, 0xFB, 0x32, 0x0F, 0x0311, 0x15};
  id.storage_capacity_bytes = 1ull << 32;
  id.storage_free_bytes = 1ull << 31;
  s.add("identify_response", frame(id));
  s.add("configure_request", frame(ConfigureRequest{}));
  s.add("read_config_response", frame(ReadConfigResponse{}));
  s.add("time_sync", joined({frame(TimeSyncRequest{123456789, true}, 2),
                             frame(TimeSyncResponse{123456789, 1000, 1010, true}, 2)}));
  s.add("start_stop",
        joined({frame(StartRecordingRequest{name, 600000}, 3),
                frame(StartRecordingResponse{name, 7, 5000000, 600000}, 3),
                frame(StopRecordingRequest{}, 4),
                frame(StopRecordingResponse{true, {name, 4096, 100, 40, 0x1234, 0}}, 4)}));
  StatusResponse st;
  st.state = ModuleState::kRecording;
  st.flags = kStatusSensorOk | kStatusStorageOk;
  st.recording = name;
  st.imu_samples = 1000;
  s.add("status", joined({frame(StatusRequest{}, 5), frame(st, 5)}));
  ListRecordingsResponse list;
  list.total = 2;
  list.count = 2;
  list.entries[0] = {name, 8192, 300, 120, 0xABCDEF01, 0};
  list.entries[1] = {*RecordingName::make("b"), 512, 0, 0, 0, kRecordingInterrupted};
  s.add("list", joined({frame(ListRecordingsRequest{0}, 6), frame(list, 6)}));
  Bytes data(600);
  for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i % 7);
  s.add("read_block", joined({frame(ReadBlockRequest{name, 0, 1200, 600}, 7),
                              frame(ReadBlockResponse{0, 1100, data}, 7),
                              frame(ReadBlockResponse{600, 1100, std::span(data).first(500)}, 7)}));
  Bytes big(kMaxBlockDataSize, 0x5A);
  s.add("read_block_max", frame(ReadBlockResponse{0, kMaxBlockDataSize, big}, 8));
  s.add("delete",
        joined({frame(DeleteRecordingRequest{name}, 9), frame(DeleteRecordingResponse{name}, 9)}));
  Bytes recs(rec::kRecordHeaderSize + rec::kImuPayloadSize);
  rec::encode_record(test::sample_imu(0, 1), recs);
  s.add("stream",
        joined({frame(StreamStartRequest{10, 5000}, 10), frame(StreamStartResponse{10, 5000}, 10),
                frame(StreamSamples{0, recs}, 10), frame(StreamStopRequest{}, 11),
                frame(StreamStopResponse{1}, 11)}));
  s.add("error", frame(ErrorResponse{ErrorCode::kRecordingInProgress, 0x09, 1, 0}, 12));
  // Unknown type, a newer and an older version (valid CRC) that a module must answer with an
  // error.
  Bytes unknown(64);
  unknown.resize(encode_frame(static_cast<MessageType>(0x42), 13, Bytes{1, 2, 3}, unknown));
  s.add("unknown_type", unknown);
  FrameHeader v3;
  v3.version = 3;
  v3.type = MessageType::kStatusRequest;
  v3.request_id = 14;
  Bytes newer(64);
  newer.resize(encode_frame(v3, Bytes{9, 9}, {}, newer));
  s.add("newer_version", newer);
  FrameHeader v1;
  v1.version = 1;
  v1.type = MessageType::kIdentifyRequest;
  v1.request_id = 1;
  Bytes older(64);
  older.resize(encode_frame(v1, {}, {}, older));
  s.add("older_version", older);
  // Noise around frames, a corrupted frame, a cut frame, back-to-back delimiters.
  std::mt19937_64 rng(41);
  const Bytes noise = test::random_bytes(rng, 40);
  s.add("garbage_between", joined({noise,
                                   {0x00},
                                   frame(StatusRequest{}, 15),
                                   noise,
                                   {0x00},
                                   frame(IdentifyRequest{}, 16)}));
  Bytes corrupt = frame(st, 17);
  corrupt[10] ^= 0x21;
  s.add("corrupt_then_good", joined({corrupt, frame(StatusRequest{}, 18)}));
  const Bytes whole = frame(list, 19);
  s.add("cut_frame",
        joined({Bytes(whole.begin(), whole.begin() + 20), {0x00}, frame(StatusRequest{}, 20)}));
  s.add("delimiters", Bytes(16, 0x00));
  s.add("byte_by_byte_hint", joined({{0x00}, frame(TimeSyncRequest{-1, false}, 21)}));  // step = 1
  ASSERT_GE(s.files.size(), 20u);
  s.write("frame_decoder");
}

Bytes recording_file(std::uint64_t start_us, std::uint32_t n, bool close,
                     std::uint8_t unit_sel = 0) {
  test::MemoryRecording m(4);
  rec::RecordingHeader h = test::sample_header(start_us);
  h.config.unit_sel = unit_sel;
  EXPECT_TRUE(m.writer().begin(h));
  m.drain();
  const auto t0 = static_cast<std::uint32_t>(start_us);
  for (std::uint32_t k = 0; k < n; ++k) {
    m.add(test::sample_imu(t0, k));
    if (k % 5 == 2)
      m.add(rec::MagRecord{t0 + k * 10'000u + 300u, {static_cast<std::int16_t>(k), 5, -7}});
    if (k % 50 == 0) m.add(rec::TemperatureRecord{t0 + k * 10'000u + 400u, 23});
    if (k == 7) m.add(rec::MarkerRecord{t0 + 70'500u, rec::MarkerKind::kHostSync, 3, 987654321});
    if (k == 9) m.add(rec::EventRecord{t0 + 90'600u, rec::EventKind::kSensorReadError, 1});
  }
  if (close) m.finish();
  return m.file();
}

TEST(FuzzSeeds, RecordingDecoderCorpus) {
  Seeds s;
  const Bytes small = recording_file(5'000'000, 60, true);
  s.add("small_closed", small);
  s.add("small_unclosed", recording_file(5'000'000, 60, false));
  s.add("header_only", recording_file(1, 0, false));
  s.add("empty_closed", recording_file(1, 0, true));
  s.add("wrap", recording_file((1ull << 32) - 300'000, 80, true));
  s.add("units", recording_file(77, 30, true, kUnitSelAccMg | kUnitSelGyrRps | kUnitSelTempF));
  s.add("truncated_mid_block", Bytes(small.begin(), small.end() - 300));
  Bytes corrupt = small;
  corrupt[2 * rec::kBlockSize + 50] ^= 0x10;
  s.add("corrupt_block", corrupt);
  Bytes stale = small;
  stale.insert(stale.end(), small.begin() + rec::kBlockSize, small.begin() + 2 * rec::kBlockSize);
  s.add("stale_tail", stale);
  // A block with an unknown tag, an extended IMU record and a malformed record.
  Bytes block(rec::kBlockSize);
  const Bytes records = {0x06, 3, 1, 2, 3, 0x01, 18, 0x10, 0x27, 0, 0, 1,    0,  2,
                         0,    3, 0, 4, 0, 5,    0,  6,    0,    9, 9, 0x02, 40, 1};
  std::copy(records.begin(), records.end(), block.begin() + rec::kBlockHeaderSize);
  rec::seal_block(
      rec::BlockSpan(block.data(), rec::kBlockSize),
      {1, 0x5EEDBEEF, static_cast<std::uint16_t>(records.size()), rec::kBlockFlagFinal});
  s.add("future_records", joined({Bytes(small.begin(), small.begin() + rec::kBlockSize), block}));
  s.add("not_a_recording", Bytes(700, 0x41));
  for (const auto& [name, bytes] : s.files) EXPECT_FALSE(bytes.empty()) << name;
  ASSERT_GE(s.files.size(), 10u);
  s.write("recording_decoder");
}

}  // namespace
}  // namespace imurig::fw
