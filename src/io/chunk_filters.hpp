// The value datasets' filter pipeline (byte shuffle, deflate level 1, then the Fletcher32
// checksum) applied to whole chunks outside HDF5, so that threads filter several chunks at once and
// the file receives them through H5Dwrite_chunk. HDF5 1.10 runs its filters inside H5Dwrite on one
// thread, and the deflate took most of the time to write a full zone file (docs/benchmarks.md).
// The bytes are HDF5's own (the test compares them with the chunks HDF5 writes); a reader cannot
// tell the two writers apart. Internal to src/.
#pragma once

#include <hdf5.h>

#include <cstddef>
#include <vector>

namespace hjzones::h5 {

// Whether every chunk of a dataset of `dims` with chunks of `chunk` is one contiguous run of the
// row-major array: the axes before some axis c have chunk length 1 and those after it are whole.
bool chunks_are_contiguous(const std::vector<hsize_t>& dims, const std::vector<hsize_t>& chunk);

// Writes the row-major array `data` (every element of dataset `dset` of shape `dims`, chunked as
// `chunk` with chunks_are_contiguous, elements of `element_bytes` bytes as in the file) chunk by
// chunk: batches filtered by as many threads as OpenMP would use (at most 8), then written in order
// with H5Dwrite_chunk. The file is the same for any thread count. Returns the first H5Dwrite_chunk
// status below 0, else 0; throws std::runtime_error if zlib fails.
herr_t write_filtered_chunks(hid_t dset, const std::vector<hsize_t>& dims,
                             const std::vector<hsize_t>& chunk, const void* data,
                             std::size_t element_bytes, bool deflate);

}  // namespace hjzones::h5
