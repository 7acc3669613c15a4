#pragma once
// Recorded run samples, compact and lossless: the layout of the `run_sample_block.data` blobs in
// the database and of `run.samples` in the run folder (one schema for both, and for their
// readers).
//
// Layout (version 1, little-endian):
//   "PRSM"  u32 version  u64 count  f64 substep_s
//   the 6 integer channels (path, point, global_point, pass, kind, contacts), each
//     u32 raw_bytes  u32 packed_bytes  packed_bytes of zlib (deflate) data
//   of `count` int32 differences from the value before;
//   the 15 double channels (t_s, force_n, lateral_force_n, compression_m, spring_force_n,
//   contact xyz, commanded TCP xyz, actual TCP xyz, joint_error_rad), each
//     u8 predictor  u32 raw_bytes  u32 packed_bytes  packed_bytes of zlib data
//   of `count` residuals of the value's bits b[i] (as uint64) against a prediction from the bits
//   before, the predictor chosen per channel: 0, b[i] XOR b[i-1]; 1 to 3, the zigzag-coded
//   difference (wrapping int64) of b[i] from b[i-1], 2 b[i-1] - b[i-2] or
//   3 b[i-1] - 3 b[i-2] + b[i-3] (lower orders for the first values); byte-transposed (every
//   residual's byte 0, then every byte 1, ...) so that the high bytes of small residuals become
//   long runs of zeros.
// The samples read back are the samples written, bit for bit (NaN payloads and -0 included).

#include <string>
#include <string_view>
#include <vector>

#include "twin/core/force_run.h"

namespace props {

// The encoded bytes of samples[first, first + count).
std::string encodeSamples(const RunSample* samples, std::size_t count, double substep_s);

// Decodes what encodeSamples wrote, appending to `out`; returns the substep. Throws InputError
// naming `where` (a file or a database row) for a truncated, corrupt or unknown-version block.
double decodeSamples(std::string_view bytes, const std::string& where, std::vector<RunSample>& out);

// A block: consecutive samples of one path and pass, encoded (encodeSamples).
struct SampleBlock {
  std::size_t first = 0, count = 0;  // the samples [first, first + count) of the run
  int path = -1, pass = 0;
  std::string data;
};

// The run cut into blocks, a block a pass (consecutive samples of one path and pass, at most
// 65,536), each encoded: the rows of run_sample_block and the body of run.samples.
std::vector<SampleBlock> encodeSampleBlocks(const std::vector<RunSample>& samples,
                                            double substep_s);

// run.samples: "PRSF" u32 version (1) u64 block count, then for each block u64 bytes and the
// block as encodeSamples wrote it.
std::string sampleFile(const std::vector<SampleBlock>& blocks);
// Reads run.samples (InputError naming the file when it is missing or corrupt).
std::vector<RunSample> readSampleFile(const std::string& path, double* substep_s = nullptr);

}  // namespace props
