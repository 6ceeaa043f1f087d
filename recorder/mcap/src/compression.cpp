#include "compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <cstring>

namespace sbnav::recorder::mcap::detail {

const char* mcap_compression_name(Compression c) {
  switch (c) {
    case Compression::zstd:
      return "zstd";
    case Compression::lz4:
      return "lz4";
    case Compression::none:
      break;
  }
  return "";
}

Compressor::Compressor(Compression kind, int level) : kind_(kind), level_(level) {
  if (kind_ == Compression::zstd) {
    zstd_ = ZSTD_createCCtx();
    if (zstd_ == nullptr) throw BagError("cannot create a zstd compression context");
  }
}

Compressor::~Compressor() { ZSTD_freeCCtx(zstd_); }

const std::vector<uint8_t>& Compressor::compress(const uint8_t* p, std::size_t n) {
  if (kind_ == Compression::zstd) {
    out_.resize(ZSTD_compressBound(n));
    const std::size_t got = ZSTD_compressCCtx(zstd_, out_.data(), out_.size(), p, n, level_);
    if (ZSTD_isError(got)) {
      throw BagError(std::string("zstd compression failed: ") + ZSTD_getErrorName(got));
    }
    out_.resize(got);
  } else if (kind_ == Compression::lz4) {
    LZ4F_preferences_t prefs;
    std::memset(&prefs, 0, sizeof prefs);
    prefs.frameInfo.blockSizeID = LZ4F_max4MB;
    prefs.frameInfo.contentSize = n;
    out_.resize(LZ4F_compressFrameBound(n, &prefs));
    const std::size_t got = LZ4F_compressFrame(out_.data(), out_.size(), p, n, &prefs);
    if (LZ4F_isError(got)) {
      throw BagError(std::string("lz4 compression failed: ") + LZ4F_getErrorName(got));
    }
    out_.resize(got);
  } else {
    out_.assign(p, p + n);
  }
  return out_;
}

Decompressor::Decompressor() = default;

Decompressor::~Decompressor() {
  ZSTD_freeDCtx(zstd_);
  if (lz4_ != nullptr) LZ4F_freeDecompressionContext(lz4_);
}

void Decompressor::decompress(const std::string& compression, const uint8_t* p, std::size_t n,
                              uint64_t uncompressed_size, ByteBlock& out, uint64_t offset) {
  const std::string where = "Chunk at offset " + std::to_string(offset) + ": ";
  if (compression.empty()) {
    if (n != uncompressed_size) {
      throw BagError(where + "uncompressed chunk of " + std::to_string(n) +
                         " bytes declares uncompressed_size " + std::to_string(uncompressed_size),
                     offset);
    }
    std::memcpy(out.reserve(std::max<std::size_t>(n, 1)), p, n);
    out.reserve(n);
    return;
  }
  const auto size = static_cast<std::size_t>(uncompressed_size);
  uint8_t* dst = out.reserve(std::max<std::size_t>(size, 1));
  out.reserve(size);
  if (compression == "zstd") {
    if (zstd_ == nullptr && (zstd_ = ZSTD_createDCtx()) == nullptr) {
      throw BagError("cannot create a zstd decompression context");
    }
    const std::size_t got = ZSTD_decompressDCtx(zstd_, dst, size, p, n);
    if (ZSTD_isError(got)) {
      throw BagError(where + "zstd decompression failed: " + ZSTD_getErrorName(got), offset);
    }
    if (got != size) {
      throw BagError(where + "zstd data decompresses to " + std::to_string(got) +
                         " bytes, the chunk declares " + std::to_string(size),
                     offset);
    }
    return;
  }
  if (compression == "lz4") {
    if (lz4_ == nullptr) {
      if (LZ4F_isError(LZ4F_createDecompressionContext(&lz4_, LZ4F_VERSION))) {
        lz4_ = nullptr;
        throw BagError("cannot create an lz4 decompression context");
      }
    } else {
      LZ4F_resetDecompressionContext(lz4_);
    }
    std::size_t src_pos = 0;
    std::size_t dst_pos = 0;
    for (;;) {
      std::size_t src_len = n - src_pos;
      std::size_t dst_len = size - dst_pos;
      const std::size_t r =
          LZ4F_decompress(lz4_, dst + dst_pos, &dst_len, p + src_pos, &src_len, nullptr);
      if (LZ4F_isError(r)) {
        throw BagError(where + "lz4 decompression failed: " + LZ4F_getErrorName(r), offset);
      }
      src_pos += src_len;
      dst_pos += dst_len;
      if (r == 0) break;  // frame complete
      if (src_len == 0 && dst_len == 0) {
        throw BagError(where + (src_pos == n ? "lz4 frame is truncated"
                                             : "lz4 data is larger than the declared "
                                               "uncompressed_size " +
                                                   std::to_string(size)),
                       offset);
      }
    }
    if (src_pos != n) {
      throw BagError(where + std::to_string(n - src_pos) + " bytes after the lz4 frame", offset);
    }
    if (dst_pos != size) {
      throw BagError(where + "lz4 data decompresses to " + std::to_string(dst_pos) +
                         " bytes, the chunk declares " + std::to_string(size),
                     offset);
    }
    return;
  }
  throw BagError(where + "unsupported compression \"" + compression + "\"", offset);
}

}  // namespace sbnav::recorder::mcap::detail
