#include "throwmap/srm_file.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "srm_test_arm.hpp"
#include "throwmap/error.hpp"

namespace throwmap {
namespace {

namespace fs = std::filesystem;

const SparseReachableMap& small_map() {
  static const SparseReachableMap map = [] {
    SrmBuildOptions o;
    o.threads = 2;
    return build_srm(test::srm_arm().world, test::srm_arm_request(3000, 21), o);
  }();
  return map;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("throwmap_test_srm_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary);
  out << bytes;
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(SrmFile, RoundTripInMemory) {
  const SparseReachableMap& map = small_map();
  const std::string bytes = serialize_srm(map);
  const SparseReachableMap back = deserialize_srm(bytes);
  EXPECT_EQ(back, map);
  EXPECT_EQ(back.header.tool_version, map.header.tool_version);
  EXPECT_EQ(serialize_srm(back), bytes);
}

TEST(SrmFile, RoundTripOnDiskAndInfo) {
  const fs::path dir = temp_dir("roundtrip");
  const fs::path path = dir / "arm.srm";
  const SparseReachableMap& map = small_map();
  save_srm(map, path);
  EXPECT_EQ(load_srm(path), map);
  const SrmFileInfo info = read_srm_info(path);
  EXPECT_TRUE(info.header.same_request(map.header));
  EXPECT_EQ(info.kept, map.size());
  EXPECT_EQ(info.rejected_collision, map.rejected_collision);
  EXPECT_EQ(info.file_bytes, fs::file_size(path));
  // On disk: 40 - 4 (3 joints here) bytes per sample plus a small header.
  EXPECT_LT(info.file_bytes, map.size() * 24 + 1024);
  // Overwrite in place; no temporary file is left behind.
  save_srm(map, path);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) entries += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(entries, 1u);
  fs::remove_all(dir);
}

TEST(SrmFile, EmptyMapRoundTrips) {
  SparseReachableMap map = small_map();
  map.rejected_collision = map.header.samples;
  map.p_BE.clear();
  map.q_active.clear();
  EXPECT_EQ(deserialize_srm(serialize_srm(map)), map);
}

TEST(SrmFile, EveryTruncationIsAnInputError) {
  const std::string bytes = serialize_srm(small_map());
  std::vector<std::size_t> cuts = {0, 1, 7, 8, 12, 15, 16, 17, 40, 100, 200};
  for (std::size_t k = 1; k <= 16; ++k) cuts.push_back(bytes.size() - k);
  cuts.push_back(bytes.size() / 2);
  for (std::size_t cut : cuts) {
    if (cut >= bytes.size()) continue;
    EXPECT_THROW(deserialize_srm(bytes.substr(0, cut)), InputError) << "cut at " << cut;
  }
  const fs::path dir = temp_dir("trunc");
  for (std::size_t cut : {std::size_t{0}, std::size_t{10}, std::size_t{300}, bytes.size() - 3}) {
    write_bytes(dir / "t.srm", bytes.substr(0, cut));
    EXPECT_THROW(load_srm(dir / "t.srm"), InputError) << cut;
    EXPECT_THROW(read_srm_info(dir / "t.srm"), InputError) << cut;
  }
  fs::remove_all(dir);
}

TEST(SrmFile, CorruptionIsDetected) {
  const std::string bytes = serialize_srm(small_map());
  // Flip one bit at many positions: header, payload, checksums.
  for (std::size_t pos = 8; pos < bytes.size(); pos += std::max<std::size_t>(1, bytes.size() / 97)) {
    std::string bad = bytes;
    bad[pos] = static_cast<char>(bad[pos] ^ 0x10);
    EXPECT_THROW(deserialize_srm(bad), InputError) << "flipped byte " << pos;
  }
  std::string bad = bytes;
  bad[bad.size() - 20] = static_cast<char>(bad[bad.size() - 20] ^ 1);
  try {
    deserialize_srm(bad);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  EXPECT_THROW(deserialize_srm(bytes + "x"), InputError);
}

TEST(SrmFileReader, PiecesAreTheLoadedMapsRows) {
  const fs::path dir = temp_dir("reader");
  const fs::path path = dir / "m.srm";
  save_srm(small_map(), path);
  const SparseReachableMap whole = load_srm(path);
  SrmFileReader reader(path);
  ASSERT_EQ(reader.size(), whole.size());
  EXPECT_EQ(reader.info().header.request_key(), whole.header.request_key());
  // Pieces of a size that does not divide the map, a piece past the end, an empty one.
  std::vector<float> p, q;
  for (std::uint64_t begin = 0; begin < whole.size(); begin += 777) {
    const SparseReachableMap piece = reader.rows(begin, 777);
    EXPECT_EQ(piece.header.dof(), whole.header.dof());
    p.insert(p.end(), piece.p_BE.begin(), piece.p_BE.end());
    q.insert(q.end(), piece.q_active.begin(), piece.q_active.end());
  }
  EXPECT_EQ(p, whole.p_BE);
  EXPECT_EQ(q, whole.q_active);
  EXPECT_EQ(reader.rows(whole.size(), 10).size(), 0u);
  EXPECT_EQ(reader.rows(whole.size() - 1, 10).size(), 1u);
  fs::remove_all(dir);
}

TEST(SrmFileReader, RefusesWhatLoadSrmRefuses) {
  const fs::path dir = temp_dir("reader_bad");
  const std::string bytes = serialize_srm(small_map());
  std::string bad = bytes;
  bad[bad.size() - 20] = static_cast<char>(bad[bad.size() - 20] ^ 1);  // in the joint values
  write_bytes(dir / "flipped.srm", bad);
  try {
    SrmFileReader reader(dir / "flipped.srm");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  write_bytes(dir / "short.srm", bytes.substr(0, bytes.size() - 9));
  EXPECT_THROW(SrmFileReader(dir / "short.srm"), InputError);
  EXPECT_THROW(SrmFileReader(dir / "missing.srm"), InputError);
  fs::remove_all(dir);
}

TEST(SrmFile, ForeignFilesAreRejectedClearly) {
  auto message = [](const std::string& bytes) {
    try {
      deserialize_srm(bytes);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("hello world, not a map").find("not a throwmap SRM file"), std::string::npos);
  EXPECT_NE(message(std::string("\x89PNG\r\n\x1a\n\0\0\0\rIHDR", 16)).find("bad magic"), std::string::npos);
  std::string future = serialize_srm(small_map());
  future[8] = 9;  // format version 9
  EXPECT_NE(message(future).find("version 9"), std::string::npos) << message(future);
  std::string huge = serialize_srm(small_map());
  huge[15] = '\x7f';  // absurd header length
  EXPECT_THROW(deserialize_srm(huge), InputError);

  const fs::path dir = temp_dir("foreign");
  EXPECT_THROW(load_srm(dir / "missing.srm"), InputError);
  EXPECT_THROW(load_srm(dir), InputError);  // a directory
  write_bytes(dir / "urdf.srm", test::kSrmArmUrdf);
  try {
    load_srm(dir / "urdf.srm");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("urdf.srm"), std::string::npos) << "names the file: " << e.what();
  }
  fs::remove_all(dir);
}

TEST(SrmFile, UnwritableTargetIsAnInputError) {
  EXPECT_THROW(save_srm(small_map(), "/nonexistent_dir_throwmap/x.srm"), InputError);
}

TEST(SrmFile, SavedBytesEqualSerializedBytes) {
  const fs::path dir = temp_dir("bytes");
  save_srm(small_map(), dir / "a.srm");
  EXPECT_EQ(read_bytes(dir / "a.srm"), serialize_srm(small_map()));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace throwmap
