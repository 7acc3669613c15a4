#include "twin/db/sample_codec.h"

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include <zlib.h>

#include "twin/core/error.h"

namespace props {
namespace {

constexpr char kMagic[4] = {'P', 'R', 'S', 'M'};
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

// How a double channel's value is predicted from the values before; the residual stored is the
// value's bits XOR the prediction's. kLinear extrapolates (2 x1 - x2: 2 x1 is exact, so the
// prediction rounds once, the same on every machine).
enum Predictor : std::uint8_t { kPrevious = 0, kLinear = 1 };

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

double predict(Predictor p, std::size_t i, double x1, double x2) {
  if (i == 0) return 0.0;
  if (p == kPrevious || i == 1) return x1;
  return 2.0 * x1 - x2;
}

// The residuals of a channel, byte-transposed: every value's byte 0, then every byte 1, ...
std::string residuals(const std::vector<double>& v, Predictor p) {
  const std::size_t n = v.size();
  std::string raw(8 * n, '\0');
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint64_t d =
        toBits(v[i]) ^ toBits(predict(p, i, i ? v[i - 1] : 0.0, i > 1 ? v[i - 2] : 0.0));
    for (int b = 0; b < 8; ++b) raw[b * n + i] = static_cast<char>((d >> (8 * b)) & 0xff);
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
  std::vector<double> v(count);
  for (int c = 0; c < kRealChannels; ++c) {
    for (std::size_t i = 0; i < count; ++i) v[i] = *reals(samples[i])[c];
    // Each predictor in turn; the channel keeps the one that packs smaller.
    std::string best;
    for (std::uint8_t p : {kPrevious, kLinear}) {
      std::string packed(1, static_cast<char>(p));
      putPacked(packed, residuals(v, static_cast<Predictor>(p)));
      if (best.empty() || packed.size() < best.size()) best = std::move(packed);
    }
    out += best;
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
    const auto p = r.get<std::uint8_t>();
    if (p != kPrevious && p != kLinear) r.fail("an unknown predictor");
    const std::string raw = r.unpacked(8 * n);
    double x1 = 0.0, x2 = 0.0;  // the values one and two before
    for (std::size_t i = 0; i < n; ++i) {
      std::uint64_t d = 0;
      for (int b = 0; b < 8; ++b) {
        d |= std::uint64_t(static_cast<unsigned char>(raw[b * n + i])) << (8 * b);
      }
      const double x = fromBits(d ^ toBits(predict(static_cast<Predictor>(p), i, x1, x2)));
      *reals(out[first + i])[c] = x;
      x2 = x1;
      x1 = x;
    }
  }
  if (r.at != bytes.size()) r.fail("trailing bytes");
  return substep;
}

std::string encodeSampleFile(const std::vector<RunSample>& samples, double substep_s) {
  return encodeSamples(samples.data(), samples.size(), substep_s);
}

std::vector<RunSample> readSampleFile(const std::string& path, double* substep_s) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": no such file");
  std::stringstream ss;
  ss << in.rdbuf();
  std::vector<RunSample> out;
  const double dt = decodeSamples(ss.str(), path, out);
  if (substep_s) *substep_s = dt;
  return out;
}

}  // namespace props
