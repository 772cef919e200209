// Error types thrown at the library's API boundaries (loading files, training, configuration).
//
// The real-time path never throws: stream parsers resynchronise and count, the estimator is noexcept.
// Every message names what was wrong and where (file, line/byte offset, key) and what was expected.
#pragma once

#include <stdexcept>
#include <string>

namespace imupose {

/// Base of every exception imupose throws on purpose.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A file or byte stream does not have the expected format (model file, BVH, CSV, YAML, ...).
class FormatError : public Error {
 public:
  using Error::Error;
};

/// An argument or input data set is unusable (NaN, mismatched sizes, too few rows, bad option).
class InvalidArgument : public Error {
 public:
  using Error::Error;
};

/// A sensor device or transport failed (cannot open, vanished, I/O error).
class DeviceError : public Error {
 public:
  using Error::Error;
};

/// Numerical trouble that could not be handled (e.g. Cholesky failure beyond the jitter bound).
class NumericalError : public Error {
 public:
  using Error::Error;
};

}  // namespace imupose
