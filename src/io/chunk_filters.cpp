#include "chunk_filters.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>

#include <omp.h>

namespace hjzones::h5 {

namespace {

// HDF5's Fletcher32 (H5Z_FILTER_FLETCHER32): Fletcher's checksum of the bytes read as big-endian
// 16-bit words (an odd last byte as the high byte of a word), both sums starting at 0 and folded
// to 16 bits at least every 360 words.
std::uint32_t fletcher32(std::span<const unsigned char> bytes) {
  std::uint32_t sum1 = 0, sum2 = 0;
  auto fold = [](std::uint32_t s) { return (s & 0xffff) + (s >> 16); };
  const std::size_t words = bytes.size() / 2;
  // 360 words keep both sums below 2^32 between folds.
  for (std::size_t w = 0; w < words;) {
    const std::size_t end = std::min(words, w + 360);
    for (; w < end; ++w) {
      sum1 += (std::uint32_t(bytes[2 * w]) << 8) | std::uint32_t(bytes[2 * w + 1]);
      sum2 += sum1;
    }
    sum1 = fold(sum1), sum2 = fold(sum2);
  }
  if (bytes.size() % 2 != 0) {
    sum1 += std::uint32_t(bytes.back()) << 8;
    sum2 += sum1;
    sum1 = fold(sum1), sum2 = fold(sum2);
  }
  sum1 = fold(sum1), sum2 = fold(sum2);
  return (sum2 << 16) | sum1;
}

// The stored bytes of one chunk: `raw` (elements of `element_bytes` bytes) byte-shuffled and
// deflated (zlib's compress2 at level 1, as H5Z_FILTER_DEFLATE calls it) if `deflate`, then the
// Fletcher32 checksum of those bytes appended, little-endian.
std::vector<unsigned char> filter_chunk(std::span<const unsigned char> raw,
                                        std::size_t element_bytes, bool deflate) {
  std::vector<unsigned char> out;
  if (deflate) {
    // Shuffle: byte b of element i goes to b * count + i.
    const std::size_t count = raw.size() / element_bytes;
    std::vector<unsigned char> shuffled(raw.size());
    for (std::size_t i = 0; i < count; ++i)
      for (std::size_t b = 0; b < element_bytes; ++b)
        shuffled[b * count + i] = raw[i * element_bytes + b];
    std::copy(raw.begin() + count * element_bytes, raw.end(),
              shuffled.begin() + count * element_bytes);
    uLongf size = compressBound(uLong(raw.size()));
    out.resize(size + 4);
    const int rc = compress2(out.data(), &size, shuffled.data(), uLong(raw.size()), 1);
    if (rc != Z_OK) throw std::runtime_error("zlib compress2 failed (" + std::to_string(rc) + ")");
    out.resize(size);
  } else {
    out.assign(raw.begin(), raw.end());
  }
  const std::uint32_t sum = fletcher32(out);
  for (int b = 0; b < 4; ++b) out.push_back(static_cast<unsigned char>(sum >> (8 * b)));
  return out;
}

// The axis whose nodes a chunk holds a run of: the first of a chunk length above 1, else the last.
std::size_t run_axis(const std::vector<hsize_t>& chunk) {
  std::size_t c = 0;
  while (c + 1 < chunk.size() && chunk[c] == 1) ++c;
  return c;
}

}  // namespace

bool chunks_are_contiguous(const std::vector<hsize_t>& dims, const std::vector<hsize_t>& chunk) {
  for (std::size_t k = run_axis(chunk) + 1; k < dims.size(); ++k)
    if (chunk[k] != dims[k]) return false;
  return true;
}

herr_t write_filtered_chunks(hid_t dset, const std::vector<hsize_t>& dims,
                             const std::vector<hsize_t>& chunk, const void* data,
                             std::size_t element_bytes, bool deflate) {
  const std::size_t rank = dims.size();
  // Row-major over the chunk grid, chunk q covers one run of the array (chunks_are_contiguous):
  // the axis c, the first whose chunks are longer than 1 (or the last), is cut into runs of
  // chunk[c] nodes, inner = the nodes of the axes after it per node of c.
  const std::size_t c = run_axis(chunk);
  hsize_t inner = 1, outer = 1;
  for (std::size_t k = c + 1; k < rank; ++k) inner *= dims[k];
  for (std::size_t k = 0; k < c; ++k) outer *= dims[k];
  const hsize_t per_c = (dims[c] + chunk[c] - 1) / chunk[c];
  const hsize_t chunks = outer * per_c, chunk_bytes = chunk[c] * inner * element_bytes;
  const auto* bytes = static_cast<const unsigned char*>(data);

  // std::thread, not OpenMP: a forked child (a test's, a Python worker's) can start threads, but
  // not always use the OpenMP team its parent left behind. At most 8 threads (more outrun a disk)
  // and 2 chunks each a batch: buffers of at most 32 MiB (the zone plan counts them).
  const hsize_t threads = hsize_t(std::clamp(omp_get_max_threads(), 1, 8));
  const hsize_t batch = 2 * threads;
  std::vector<std::vector<unsigned char>> filtered(batch);
  std::vector<std::string> errors(threads);
  for (hsize_t first = 0; first < chunks; first += batch) {
    const hsize_t n = std::min(batch, chunks - first);
    auto filter = [&](hsize_t t) {
      try {
        for (hsize_t i = t; i < n; i += threads) {
          const hsize_t q = first + i, o = q / per_c, j = q % per_c;
          const hsize_t nodes = std::min(chunk[c], dims[c] - j * chunk[c]);
          const unsigned char* run = bytes + (o * dims[c] + j * chunk[c]) * inner * element_bytes;
          if (nodes == chunk[c]) {
            filtered[i] = filter_chunk({run, chunk_bytes}, element_bytes, deflate);
          } else {  // the last chunk along c: HDF5 stores a whole chunk, the rest zero
            std::vector<unsigned char> whole(chunk_bytes, 0);
            std::copy_n(run, nodes * inner * element_bytes, whole.begin());
            filtered[i] = filter_chunk(whole, element_bytes, deflate);
          }
        }
      } catch (const std::exception& e) {
        errors[t] = e.what();
      }
    };
    {
      std::vector<std::jthread> workers;
      for (hsize_t t = 1; t < std::min(threads, n); ++t) workers.emplace_back(filter, t);
      filter(0);
    }
    for (const std::string& e : errors)
      if (!e.empty()) throw std::runtime_error(e);
    for (hsize_t i = 0; i < n; ++i) {
      const hsize_t q = first + i;
      std::vector<hsize_t> offset(rank, 0);
      hsize_t o = q / per_c;
      offset[c] = (q % per_c) * chunk[c];
      for (std::size_t k = c; k-- > 0;) offset[k] = o % dims[k], o /= dims[k];
      const herr_t status = H5Dwrite_chunk(dset, H5P_DEFAULT, 0, offset.data(), filtered[i].size(),
                                           filtered[i].data());
      if (status < 0) return status;
    }
  }
  return 0;
}

}  // namespace hjzones::h5
