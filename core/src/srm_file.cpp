#include "throwmap/srm_file.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

#include "srm_detail.hpp"
#include "throwmap/atomic_file.hpp"
#include "throwmap/error.hpp"

namespace throwmap {

namespace {

// "TMSRM" + CR LF SUB (like PNG: catches text-mode mangling and `type` on Windows).
constexpr char kMagic[8] = {'T', 'M', 'S', 'R', 'M', '\r', '\n', '\x1a'};
constexpr std::size_t kPrefixBytes = 16;         // magic, u32 version, u32 header length
constexpr std::uint32_t kMaxHeaderBytes = 1u << 20;
constexpr std::uint32_t kMaxString = 4096;
constexpr std::uint8_t kFloat32 = 1;

// Streaming version of srm_detail::payload_checksum: the same value for any split.
class Checksum {
 public:
  void update(const void* data, std::size_t n) {
    const auto* p = static_cast<const char*>(data);
    total_ += n;
    while (n > 0 && pending_ > 0) {
      buf_[pending_++] = *p++;
      --n;
      if (pending_ == 8) {
        word(buf_);
        pending_ = 0;
      }
    }
    for (; n >= 8; n -= 8, p += 8) word(p);
    for (; n > 0; --n) buf_[pending_++] = *p++;
  }
  std::uint64_t final() const {
    std::uint64_t h = h_;
    for (std::size_t i = 0; i < pending_; ++i) h = (h ^ static_cast<unsigned char>(buf_[i])) * 0x100000001b3ULL;
    h ^= total_;
    h *= 0x9E3779B97F4A7C15ULL;
    return h ^ (h >> 31);
  }

 private:
  void word(const char* p) {
    std::uint64_t w;
    std::memcpy(&w, p, 8);
    h_ = (h_ ^ w) * 0x100000001b3ULL;
    h_ ^= h_ >> 29;
  }
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
  std::uint64_t total_ = 0;
  char buf_[8] = {};
  std::size_t pending_ = 0;
};

class Writer {
 public:
  std::string out;
  template <class T>
  void pod(T v) {
    out.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void str(const std::string& s) {
    pod(static_cast<std::uint32_t>(s.size()));
    out += s;
  }
};

class Reader {
 public:
  Reader(const char* data, std::size_t size, const std::string& what) : data_(data), size_(size), what_(what) {}
  template <class T>
  T pod(const char* field) {
    need(sizeof(T), field);
    T v;
    std::memcpy(&v, data_ + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  double finite(const char* field) {
    const double v = pod<double>(field);
    if (!std::isfinite(v)) fail(std::string("header field '") + field + "' is not finite");
    return v;
  }
  std::string str(const char* field) {
    const auto n = pod<std::uint32_t>(field);
    if (n > kMaxString) fail(std::string("header field '") + field + "' is longer than 4096 bytes");
    need(n, field);
    std::string s(data_ + pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t remaining() const { return size_ - pos_; }
  [[noreturn]] void fail(const std::string& rule) const { throw InputError(what_, rule); }

 private:
  void need(std::size_t n, const char* field) const {
    if (size_ - pos_ < n) fail(std::string("truncated header (while reading '") + field + "')");
  }
  const char* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  std::string what_;
};

std::string encode_header(const SparseReachableMap& map) {
  const SrmHeader& h = map.header;
  Writer w;
  w.pod<std::uint32_t>(h.sampler_version);
  w.str(h.tool_version);
  w.str(h.model_name);
  w.pod<std::uint64_t>(h.model_hash);
  w.pod<std::uint64_t>(h.acm_hash);
  w.str(h.chain_base);
  w.str(h.chain_tip);
  for (int k = 0; k < 3; ++k) w.pod<double>(h.p_TE[k]);
  w.pod<std::uint32_t>(static_cast<std::uint32_t>(h.active.size()));
  for (const auto& a : h.active) {
    w.str(a.name);
    w.pod<double>(a.lower);
    w.pod<double>(a.upper);
  }
  w.pod<std::uint32_t>(static_cast<std::uint32_t>(h.static_joints.size()));
  for (const auto& s : h.static_joints) {
    w.str(s.name);
    w.pod<double>(s.value);
  }
  w.pod<std::uint64_t>(h.seed);
  w.pod<std::uint64_t>(h.samples);
  w.pod<std::uint8_t>(static_cast<std::uint8_t>(h.mode));
  w.pod<std::uint8_t>(static_cast<std::uint8_t>(h.mesh_fit));
  w.pod<double>(h.inflation);
  w.pod<double>(h.margin);
  w.pod<std::uint8_t>(kFloat32);  // positions
  w.pod<std::uint8_t>(kFloat32);  // joint values
  w.pod<std::uint64_t>(map.size());
  w.pod<std::uint64_t>(map.rejected_collision);
  return w.out;
}

std::string encode_prefix(std::uint32_t header_bytes) {
  Writer w;
  w.out.append(kMagic, sizeof kMagic);
  w.pod<std::uint32_t>(kSrmFormatVersion);
  w.pod<std::uint32_t>(header_bytes);
  return w.out;
}

// Magic and version, then the header length.
std::uint32_t decode_prefix(const char* data, std::size_t n, const std::string& what) {
  if (n < sizeof kMagic || std::memcmp(data, kMagic, sizeof kMagic) != 0)
    throw InputError(what, "not a throwmap SRM file (bad magic)");
  if (n < kPrefixBytes) throw InputError(what, "truncated before the header");
  std::uint32_t version;
  std::uint32_t header_bytes;
  std::memcpy(&version, data + 8, 4);
  std::memcpy(&header_bytes, data + 12, 4);
  if (version != kSrmFormatVersion)
    throw InputError(what, "SRM format version " + std::to_string(version) + " is not supported (this tool reads " +
                               std::to_string(kSrmFormatVersion) + ")");
  if (header_bytes > kMaxHeaderBytes) throw InputError(what, "header length " + std::to_string(header_bytes) + " is implausible");
  return header_bytes;
}

// `data` = header bytes followed by their 8-byte checksum.
SrmFileInfo decode_header(const char* data, std::size_t header_bytes, const std::string& what) {
  std::uint64_t stored;
  std::memcpy(&stored, data + header_bytes, 8);
  if (srm_detail::payload_checksum(data, header_bytes) != stored) throw InputError(what, "header checksum mismatch (corrupted file)");
  Reader r(data, header_bytes, what);
  SrmFileInfo info;
  SrmHeader& h = info.header;
  h.sampler_version = r.pod<std::uint32_t>("sampler_version");
  h.tool_version = r.str("tool_version");
  h.model_name = r.str("model_name");
  h.model_hash = r.pod<std::uint64_t>("model_hash");
  h.acm_hash = r.pod<std::uint64_t>("acm_hash");
  h.chain_base = r.str("chain_base");
  h.chain_tip = r.str("chain_tip");
  for (int k = 0; k < 3; ++k) h.p_TE[k] = r.finite("p_TE");
  const auto n_active = r.pod<std::uint32_t>("active count");
  if (n_active == 0 || n_active > kMaxSrmActiveJoints) r.fail("active joint count " + std::to_string(n_active) + " out of [1, 64]");
  for (std::uint32_t k = 0; k < n_active; ++k) {
    SrmActiveJoint a;
    a.name = r.str("active name");
    a.lower = r.finite("active lower");
    a.upper = r.finite("active upper");
    if (a.lower > a.upper) r.fail("active joint '" + a.name + "' has lower > upper");
    h.active.push_back(std::move(a));
  }
  const auto n_static = r.pod<std::uint32_t>("static count");
  if (n_static > 100000) r.fail("static joint count " + std::to_string(n_static) + " is implausible");
  for (std::uint32_t k = 0; k < n_static; ++k) {
    SrmStaticJoint s;
    s.name = r.str("static name");
    s.value = r.finite("static value");
    h.static_joints.push_back(std::move(s));
  }
  h.seed = r.pod<std::uint64_t>("seed");
  h.samples = r.pod<std::uint64_t>("samples");
  const auto mode = r.pod<std::uint8_t>("mode");
  const auto fit = r.pod<std::uint8_t>("mesh_fit");
  if (mode > static_cast<std::uint8_t>(CollisionMode::kMesh)) r.fail("unknown collision mode " + std::to_string(mode));
  if (fit > static_cast<std::uint8_t>(MeshProxyFit::kPrimitive)) r.fail("unknown mesh fit " + std::to_string(fit));
  h.mode = static_cast<CollisionMode>(mode);
  h.mesh_fit = static_cast<MeshProxyFit>(fit);
  h.inflation = r.finite("inflation");
  h.margin = r.finite("margin");
  if (r.pod<std::uint8_t>("position encoding") != kFloat32 || r.pod<std::uint8_t>("joint encoding") != kFloat32)
    r.fail("unknown sample encoding");
  info.kept = r.pod<std::uint64_t>("kept");
  info.rejected_collision = r.pod<std::uint64_t>("rejected_collision");
  if (r.remaining() != 0) r.fail("header has " + std::to_string(r.remaining()) + " unexpected trailing bytes");
  if (h.samples > kMaxSrmSamples) r.fail("sample count " + std::to_string(h.samples) + " exceeds the limit");
  if (info.kept + info.rejected_collision != h.samples) r.fail("kept + rejected does not equal the sample count");
  return info;
}

std::uint64_t payload_bytes(const SrmFileInfo& info) {
  return info.kept * (3 + info.header.dof()) * sizeof(float);
}

std::uint64_t expected_file_bytes(std::uint32_t header_bytes, const SrmFileInfo& info) {
  return kPrefixBytes + header_bytes + 8 + payload_bytes(info) + 8;
}

void check_map(const SparseReachableMap& map) {
  TM_ASSERT(map.p_BE.size() % 3 == 0);
  TM_ASSERT(map.q_active.size() == map.size() * map.header.dof());
}

std::string describe(const std::filesystem::path& path) { return "SRM file '" + path.string() + "'"; }

}  // namespace

std::string serialize_srm(const SparseReachableMap& map) {
  check_map(map);
  const std::string header = encode_header(map);
  std::string out = encode_prefix(static_cast<std::uint32_t>(header.size()));
  out += header;
  const std::uint64_t hsum = srm_detail::payload_checksum(header.data(), header.size());
  out.append(reinterpret_cast<const char*>(&hsum), 8);
  Checksum sum;
  sum.update(map.p_BE.data(), map.p_BE.size() * sizeof(float));
  sum.update(map.q_active.data(), map.q_active.size() * sizeof(float));
  out.append(reinterpret_cast<const char*>(map.p_BE.data()), map.p_BE.size() * sizeof(float));
  out.append(reinterpret_cast<const char*>(map.q_active.data()), map.q_active.size() * sizeof(float));
  const std::uint64_t psum = sum.final();
  out.append(reinterpret_cast<const char*>(&psum), 8);
  return out;
}

SparseReachableMap deserialize_srm(const std::string& bytes, const std::string& what) {
  const std::uint32_t hb = decode_prefix(bytes.data(), bytes.size(), what);
  if (bytes.size() < kPrefixBytes + hb + 8) throw InputError(what, "truncated header");
  const SrmFileInfo info = decode_header(bytes.data() + kPrefixBytes, hb, what);
  const std::uint64_t expect = expected_file_bytes(hb, info);
  if (bytes.size() < expect) throw InputError(what, "truncated: " + std::to_string(bytes.size()) + " of " + std::to_string(expect) + " bytes");
  if (bytes.size() > expect) throw InputError(what, std::to_string(bytes.size() - expect) + " unexpected bytes after the payload");
  SparseReachableMap map;
  map.header = info.header;
  map.rejected_collision = info.rejected_collision;
  const char* p = bytes.data() + kPrefixBytes + hb + 8;
  map.p_BE.resize(3 * info.kept);
  map.q_active.resize(info.header.dof() * info.kept);
  std::memcpy(map.p_BE.data(), p, map.p_BE.size() * sizeof(float));
  std::memcpy(map.q_active.data(), p + map.p_BE.size() * sizeof(float), map.q_active.size() * sizeof(float));
  Checksum sum;
  sum.update(p, payload_bytes(info));
  std::uint64_t stored;
  std::memcpy(&stored, p + payload_bytes(info), 8);
  if (sum.final() != stored) throw InputError(what, "payload checksum mismatch (corrupted file)");
  return map;
}

namespace {

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

// Opens the file and reads prefix and header; leaves the stream at the payload.
SrmFileInfo open_and_read_header(const std::filesystem::path& path, File& file, std::uint32_t& header_bytes) {
  const std::string what = describe(path);
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(what, "cannot read: " + ec.message());
  file.reset(std::fopen(path.c_str(), "rb"));
  if (!file) throw InputError(what, std::string("cannot open: ") + std::strerror(errno));
  char prefix[kPrefixBytes];
  const std::size_t got = std::fread(prefix, 1, kPrefixBytes, file.get());
  header_bytes = decode_prefix(prefix, got, what);
  std::string header(header_bytes + 8, '\0');
  if (std::fread(header.data(), 1, header.size(), file.get()) != header.size()) throw InputError(what, "truncated header");
  SrmFileInfo info = decode_header(header.data(), header_bytes, what);
  info.file_bytes = size;
  const std::uint64_t expect = expected_file_bytes(header_bytes, info);
  if (size < expect) throw InputError(what, "truncated: " + std::to_string(size) + " of " + std::to_string(expect) + " bytes");
  if (size > expect) throw InputError(what, std::to_string(size - expect) + " unexpected bytes after the payload");
  return info;
}

}  // namespace

SrmFileInfo read_srm_info(const std::filesystem::path& path) {
  File file;
  std::uint32_t hb = 0;
  return open_and_read_header(path, file, hb);
}

SparseReachableMap load_srm(const std::filesystem::path& path) {
  const std::string what = describe(path);
  File file;
  std::uint32_t hb = 0;
  const SrmFileInfo info = open_and_read_header(path, file, hb);
  SparseReachableMap map;
  map.header = info.header;
  map.rejected_collision = info.rejected_collision;
  map.p_BE.resize(3 * info.kept);
  map.q_active.resize(info.header.dof() * info.kept);
  std::uint64_t stored = 0;
  if (std::fread(map.p_BE.data(), sizeof(float), map.p_BE.size(), file.get()) != map.p_BE.size() ||
      std::fread(map.q_active.data(), sizeof(float), map.q_active.size(), file.get()) != map.q_active.size() ||
      std::fread(&stored, 8, 1, file.get()) != 1)
    throw InputError(what, "truncated payload");
  Checksum sum;
  sum.update(map.p_BE.data(), map.p_BE.size() * sizeof(float));
  sum.update(map.q_active.data(), map.q_active.size() * sizeof(float));
  if (sum.final() != stored) throw InputError(what, "payload checksum mismatch (corrupted file)");
  return map;
}

SrmFileReader::SrmFileReader(const std::filesystem::path& path) : path_(path) {
  const std::string what = describe(path);
  File file;
  std::uint32_t hb = 0;
  info_ = open_and_read_header(path, file, hb);
  payload_offset_ = kPrefixBytes + hb + 8;
  // The payload checksum, streamed: the bytes are read once here and again per piece
  // (from the page cache), instead of held.
  constexpr std::size_t kPiece = 1 << 20;
  std::vector<char> buf(kPiece);
  Checksum sum;
  std::uint64_t left = payload_bytes(info_);
  while (left > 0) {
    const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(left, kPiece));
    if (std::fread(buf.data(), 1, n, file.get()) != n) throw InputError(what, "truncated payload");
    sum.update(buf.data(), n);
    left -= n;
  }
  std::uint64_t stored = 0;
  if (std::fread(&stored, 8, 1, file.get()) != 1) throw InputError(what, "truncated payload");
  if (sum.final() != stored) throw InputError(what, "payload checksum mismatch (corrupted file)");
  file_ = file.release();
}

SrmFileReader::~SrmFileReader() {
  if (file_) std::fclose(file_);
}

void SrmFileReader::read_at(std::uint64_t offset, void* out, std::size_t bytes) {
  if (bytes == 0) return;
  // The file was whole when opened; failing now is the disk's or another process's doing.
  if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 || std::fread(out, 1, bytes, file_) != bytes)
    throw std::runtime_error(describe(path_) + ": cannot read back its checked payload: " + std::strerror(errno));
}

SparseReachableMap SrmFileReader::rows(std::uint64_t begin, std::uint64_t n) {
  begin = std::min(begin, info_.kept);
  n = std::min(n, info_.kept - begin);
  const std::size_t dof = info_.header.dof();
  SparseReachableMap piece;
  piece.header = info_.header;
  piece.rejected_collision = info_.rejected_collision;
  piece.p_BE.resize(3 * n);
  piece.q_active.resize(dof * n);
  // Positions are one block (3 floats per row), joint values the next (dof per row).
  read_at(payload_offset_ + 12 * begin, piece.p_BE.data(), piece.p_BE.size() * sizeof(float));
  read_at(payload_offset_ + 12 * info_.kept + 4 * dof * begin, piece.q_active.data(),
          piece.q_active.size() * sizeof(float));
  return piece;
}

void save_srm(const SparseReachableMap& map, const std::filesystem::path& path) {
  check_map(map);
  const std::string what = describe(path);
  const std::string header = encode_header(map);
  const std::string prefix = encode_prefix(static_cast<std::uint32_t>(header.size()));
  const std::uint64_t hsum = srm_detail::payload_checksum(header.data(), header.size());
  Checksum sum;
  sum.update(map.p_BE.data(), map.p_BE.size() * sizeof(float));
  sum.update(map.q_active.data(), map.q_active.size() * sizeof(float));
  const std::uint64_t psum = sum.final();

  // Readers see the old file or the complete new one (tmp + fsync + rename).
  AtomicFile file(path, what);
  file.write(prefix);
  file.write(header);
  file.write(&hsum, sizeof hsum);
  file.write(map.p_BE.data(), map.p_BE.size() * sizeof(float));
  file.write(map.q_active.data(), map.q_active.size() * sizeof(float));
  file.write(&psum, sizeof psum);
  file.commit();
}

}  // namespace throwmap
