// Chunk compression: zstd (one frame) and lz4 (LZ4 frame format), with contexts and output
// buffers reused from chunk to chunk.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "io.hpp"
#include "sbnav/recorder/mcap/mcap.hpp"

struct ZSTD_CCtx_s;
struct ZSTD_DCtx_s;
struct LZ4F_dctx_s;

namespace sbnav::recorder::mcap::detail {

// The MCAP compression string of a chunk ("" for none).
const char* mcap_compression_name(Compression c);

class Compressor {
 public:
  Compressor(Compression kind, int level);
  ~Compressor();
  Compressor(const Compressor&) = delete;
  Compressor& operator=(const Compressor&) = delete;
  // Compresses n bytes; the result stays valid until the next call.
  const std::vector<uint8_t>& compress(const uint8_t* p, std::size_t n);

 private:
  Compression kind_;
  int level_;
  ZSTD_CCtx_s* zstd_ = nullptr;
  std::vector<uint8_t> out_;
};

class Decompressor {
 public:
  Decompressor();
  ~Decompressor();
  Decompressor(const Decompressor&) = delete;
  Decompressor& operator=(const Decompressor&) = delete;
  // Decompresses a chunk's records into `out` (exactly `uncompressed_size` bytes) or throws
  // BagError naming `offset` (the chunk's).
  void decompress(const std::string& compression, const uint8_t* p, std::size_t n,
                  uint64_t uncompressed_size, ByteBlock& out, uint64_t offset);

 private:
  ZSTD_DCtx_s* zstd_ = nullptr;
  LZ4F_dctx_s* lz4_ = nullptr;
};

}  // namespace sbnav::recorder::mcap::detail
