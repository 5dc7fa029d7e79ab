// An HDF5 file driver for writing new files in which an I/O failure never reaches HDF5.
//
// HDF5 1.10 does not survive a failed H5Fclose: when the close cannot flush (disk full, a
// file-size limit, EIO), it frees the file's memory but keeps its ID, and the library's exit
// handler then crashes on that ID (HDF5 pull request 2291; neither a second H5Fclose nor leaving
// the file to the exit handler avoids it). This driver writes with pwrite like HDF5's default
// `sec2` driver, but it records the first failed write, truncate or close in a WriteErrors and
// reports success to HDF5. Later writes are dropped (metadata ones are kept in memory so that HDF5
// reads back what it wrote), so the close always succeeds; the caller checks WriteErrors after each
// step and throws. The files are ordinary HDF5 files: the driver stores nothing in them. It
// creates new files only (O_CREAT | O_EXCL | O_NOFOLLOW, whatever H5Fcreate's flags). Internal to
// src/.
#pragma once

#include <string>

#include "hdf5_support.hpp"

namespace hjzones::h5 {

// The first I/O error of a file written through the driver.
struct WriteErrors {
  int error = 0;          // errno of the first failure; 0: none
  std::string operation;  // what failed: "open", "write", "truncate", "close"
  bool failed() const { return error != 0; }
  // E.g. "write failed: No space left on device".
  std::string message() const;
};

// A file-access property list for H5Fcreate that selects the driver, records the file's I/O errors
// in `errors` (which must outlive the file) and closes files with H5F_CLOSE_STRONG (so that
// H5Fclose also closes objects left open by an error path). Call inside an Hdf5Session.
Handle error_latching_fapl(WriteErrors& errors, const std::string& path);

}  // namespace hjzones::h5
