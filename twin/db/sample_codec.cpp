#include "twin/db/sample_codec.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include <zlib.h>

#include "twin/core/error.h"

namespace props {
namespace {

constexpr char kMagic[4] = {'P', 'R', 'S', 'M'};      // a block
constexpr char kFileMagic[4] = {'P', 'R', 'S', 'F'};  // run.samples
constexpr std::uint32_t kVersion = 1;
constexpr int kIntChannels = 6;
constexpr int kRealChannels = 15;
// A block's count is bounded so that a corrupt header cannot ask for terabytes.
constexpr std::uint64_t kMaxSamples = std::uint64_t(1) << 32;

void ints(const RunSample& x, std::array<std::int32_t, kIntChannels>& v) {
  v = {x.path, x.point, x.global_point, x.pass, static_cast<std::int32_t>(x.kind), x.contacts};
}

void setInts(RunSample& x, const std::array<std::int32_t, kIntChannels>& v) {
  x.path = v[0];
  x.point = v[1];
  x.global_point = v[2];
  x.pass = v[3];
  x.kind = static_cast<MoveKind>(v[4]);
  x.contacts = v[5];
}

template <class Sample>
auto reals(Sample& x) -> std::array<decltype(&x.t_s), kRealChannels> {
  return {&x.t_s,
          &x.force_n,
          &x.lateral_force_n,
          &x.compression_m,
          &x.spring_force_n,
          &x.p_W_contact.x(),
          &x.p_W_contact.y(),
          &x.p_W_contact.z(),
          &x.p_WC_cmd.x(),
          &x.p_WC_cmd.y(),
          &x.p_WC_cmd.z(),
          &x.p_WC.x(),
          &x.p_WC.y(),
          &x.p_WC.z(),
          &x.joint_error_rad};
}

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

// How a double channel's value is predicted from the values before, and what is stored: kXor,
// the value's bits XOR the bits of the value before; kDelta1..3, the zigzag-coded difference of
// the bits (as int64) from their extrapolation of order 1 to 3 (b1, 2 b1 - b2, 3 b1 - 3 b2 + b3),
// in wrapping integer arithmetic: exact, the same on every machine. For doubles of one sign and
// exponent the bits are linear in the value, so a smooth signal leaves small residuals.
enum Predictor : std::uint8_t { kXor = 0, kDelta1 = 1, kDelta2 = 2, kDelta3 = 3 };

std::uint64_t toBits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, 8);
  return b;
}

double fromBits(std::uint64_t b) {
  double v;
  std::memcpy(&v, &b, 8);
  return v;
}

// The prediction of value i from the bits of the three before it (b1 the last).
std::uint64_t predict(Predictor p, std::size_t i, std::uint64_t b1, std::uint64_t b2,
                      std::uint64_t b3) {
  const int order = static_cast<int>(std::min<std::size_t>(p, i));
  if (order == 1) return b1;
  if (order == 2) return 2 * b1 - b2;
  if (order == 3) return 3 * b1 - 3 * b2 + b3;
  return 0;
}

std::uint64_t residual(Predictor p, std::uint64_t b, std::uint64_t prediction) {
  if (p == kXor) return b ^ prediction;
  const std::uint64_t d = b - prediction;  // zigzag: small of either sign -> small
  return (d << 1) ^ (0 - (d >> 63));
}

std::uint64_t unresidual(Predictor p, std::uint64_t r, std::uint64_t prediction) {
  if (p == kXor) return r ^ prediction;
  return prediction + ((r >> 1) ^ (0 - (r & 1)));
}

// The residuals of a channel, byte-transposed (every value's byte 0, then every byte 1, ...);
// `cost` adds up their significant bits, an estimate of what deflate will make of them.
std::string residuals(const std::vector<std::uint64_t>& b, Predictor p, std::uint64_t* cost) {
  const std::size_t n = b.size();
  std::string raw(cost ? 0 : 8 * n, '\0');
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t r = residual(
        p, b[i], predict(p, i, i ? b[i - 1] : 0, i > 1 ? b[i - 2] : 0, i > 2 ? b[i - 3] : 0));
    if (cost) {
      *cost += r ? 64 - static_cast<std::uint64_t>(__builtin_clzll(r)) : 0;
      continue;
    }
    for (int k = 0; k < 8; ++k) raw[k * n + i] = static_cast<char>((r >> (8 * k)) & 0xff);
  }
  return raw;
}

void putPacked(std::string& out, const std::string& raw) {
  uLongf packed = compressBound(raw.size());
  std::string buf(packed, '\0');
  compress2(reinterpret_cast<Bytef*>(buf.data()), &packed,
            reinterpret_cast<const Bytef*>(raw.data()), raw.size(), 6);
  put<std::uint32_t>(out, static_cast<std::uint32_t>(raw.size()));
  put<std::uint32_t>(out, static_cast<std::uint32_t>(packed));
  out.append(buf.data(), packed);
}

// Reads the bytes of one block in order, with bounds checks.
struct Reader {
  std::string_view bytes;
  const std::string& where;
  std::size_t at = 0;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(where + ": corrupt run samples (" + what + " at byte " + std::to_string(at) +
                     ")");
  }
  template <class T>
  T get() {
    if (bytes.size() - at < sizeof(T)) fail("truncated");
    T v;
    std::memcpy(&v, bytes.data() + at, sizeof(T));
    at += sizeof(T);
    return v;
  }
  std::string unpacked(std::size_t expected) {
    const auto raw = get<std::uint32_t>(), packed = get<std::uint32_t>();
    if (raw != expected) fail("a channel of the wrong length");
    if (bytes.size() - at < packed) fail("truncated");
    std::string out(raw, '\0');
    uLongf n = raw;
    if (uncompress(reinterpret_cast<Bytef*>(out.data()), &n,
                   reinterpret_cast<const Bytef*>(bytes.data() + at), packed) != Z_OK ||
        n != raw) {
      fail("a channel that does not inflate");
    }
    at += packed;
    return out;
  }
};

}  // namespace

std::string encodeSamples(const RunSample* samples, std::size_t count, double substep_s) {
  std::string out(kMagic, 4);
  put<std::uint32_t>(out, kVersion);
  put<std::uint64_t>(out, count);
  put<double>(out, substep_s);
  std::string raw;
  for (int c = 0; c < kIntChannels; ++c) {
    raw.assign(4 * count, '\0');
    std::array<std::int32_t, kIntChannels> v{}, before{};
    for (std::size_t i = 0; i < count; ++i) {
      ints(samples[i], v);
      const std::int32_t d = v[c] - before[c];
      std::memcpy(raw.data() + 4 * i, &d, 4);
      before = v;
    }
    putPacked(out, raw);
  }
  std::vector<std::uint64_t> b(count);
  for (int c = 0; c < kRealChannels; ++c) {
    for (std::size_t i = 0; i < count; ++i) b[i] = toBits(*reals(samples[i])[c]);
    // The predictor whose residuals have the fewest significant bits.
    Predictor best = kXor;
    std::uint64_t best_cost = ~std::uint64_t(0);
    for (Predictor p : {kXor, kDelta1, kDelta2, kDelta3}) {
      std::uint64_t cost = 0;
      residuals(b, p, &cost);
      if (cost < best_cost) {
        best = p;
        best_cost = cost;
      }
    }
    put<std::uint8_t>(out, best);
    putPacked(out, residuals(b, best, nullptr));
  }
  return out;
}

double decodeSamples(std::string_view bytes, const std::string& where,
                     std::vector<RunSample>& out) {
  Reader r{bytes, where};
  if (bytes.size() < 4 || std::memcmp(bytes.data(), kMagic, 4) != 0) r.fail("no PRSM header");
  r.at = 4;
  if (r.get<std::uint32_t>() != kVersion) r.fail("an unknown version");
  const auto count = r.get<std::uint64_t>();
  const double substep = r.get<double>();
  // Each sample takes at least a bit of each channel: a count beyond that is corrupt.
  if (count > kMaxSamples || count > 64 * bytes.size() + 64) r.fail("a sample count out of range");
  const std::size_t n = static_cast<std::size_t>(count), first = out.size();
  out.resize(first + n);
  for (int c = 0; c < kIntChannels; ++c) {
    const std::string raw = r.unpacked(4 * n);
    std::array<std::int32_t, kIntChannels> v{}, before{};
    for (std::size_t i = 0; i < n; ++i) {
      if (i > 0) ints(out[first + i - 1], before);
      ints(out[first + i], v);
      std::int32_t d;
      std::memcpy(&d, raw.data() + 4 * i, 4);
      v[c] = (i > 0 ? before[c] : 0) + d;
      setInts(out[first + i], v);
    }
  }
  for (int c = 0; c < kRealChannels; ++c) {
    const auto p = static_cast<Predictor>(r.get<std::uint8_t>());
    if (p > kDelta3) r.fail("an unknown predictor");
    const std::string raw = r.unpacked(8 * n);
    std::uint64_t b1 = 0, b2 = 0, b3 = 0;  // the bits of the values one, two, three before
    for (std::size_t i = 0; i < n; ++i) {
      std::uint64_t res = 0;
      for (int k = 0; k < 8; ++k) {
        res |= std::uint64_t(static_cast<unsigned char>(raw[k * n + i])) << (8 * k);
      }
      const std::uint64_t b = unresidual(p, res, predict(p, i, b1, b2, b3));
      *reals(out[first + i])[c] = fromBits(b);
      b3 = b2;
      b2 = b1;
      b1 = b;
    }
  }
  if (r.at != bytes.size()) r.fail("trailing bytes");
  return substep;
}

std::vector<SampleBlock> encodeSampleBlocks(const std::vector<RunSample>& samples,
                                            double substep_s) {
  constexpr std::size_t kMaxBlock = 1 << 16;
  std::vector<SampleBlock> blocks;
  for (std::size_t first = 0; first < samples.size();) {
    std::size_t end = first + 1;
    while (end < samples.size() && end - first < kMaxBlock &&
           samples[end].path == samples[first].path && samples[end].pass == samples[first].pass) {
      ++end;
    }
    SampleBlock b;
    b.first = first;
    b.count = end - first;
    b.path = samples[first].path;
    b.pass = samples[first].pass;
    b.data = encodeSamples(samples.data() + first, b.count, substep_s);
    blocks.push_back(std::move(b));
    first = end;
  }
  return blocks;
}

std::string sampleFile(const std::vector<SampleBlock>& blocks) {
  std::string out(kFileMagic, 4);
  put<std::uint32_t>(out, kVersion);
  put<std::uint64_t>(out, blocks.size());
  for (const SampleBlock& b : blocks) {
    put<std::uint64_t>(out, b.data.size());
    out += b.data;
  }
  return out;
}

std::vector<RunSample> readSampleFile(const std::string& path, double* substep_s) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": no such file");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  Reader r{bytes, path};
  if (bytes.size() < 4 || std::memcmp(bytes.data(), kFileMagic, 4) != 0) r.fail("no PRSF header");
  r.at = 4;
  if (r.get<std::uint32_t>() != kVersion) r.fail("an unknown version");
  const auto blocks = r.get<std::uint64_t>();
  std::vector<RunSample> out;
  double dt = 0.0;
  for (std::uint64_t k = 0; k < blocks; ++k) {
    const auto n = r.get<std::uint64_t>();
    if (bytes.size() - r.at < n) r.fail("a truncated block");
    dt = decodeSamples(std::string_view(bytes).substr(r.at, n),
                       path + " (block " + std::to_string(k) + ")", out);
    r.at += n;
  }
  if (r.at != bytes.size()) r.fail("trailing bytes");
  if (substep_s) *substep_s = dt;
  return out;
}

}  // namespace props
