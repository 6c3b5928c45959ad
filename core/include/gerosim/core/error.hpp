#pragma once
// Errors and exit codes shared by every gerosim library and app (see docs/exit-codes.md).
#include <stdexcept>
#include <string>

namespace gerosim {

/// Process exit codes; one table for all apps, documented in docs/exit-codes.md.
enum class ExitCode : int {
  ok = 0,
  usage = 2,      ///< bad command line
  input = 3,      ///< bad input file or value (case, CAD file, table)
  geometry = 4,   ///< valid input that gives impossible geometry (interference, self-intersection)
  io = 5,         ///< file could not be read or written
  numerical = 6,  ///< a numerical method failed (solver, root finder)
  internal = 70,  ///< a bug: please report it
};

/// Base of all gerosim errors; carries the exit code an app should return.
class Error : public std::runtime_error {
public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const noexcept { return code_; }

private:
  ExitCode code_;
};

/// Bad input: the message names the file, the line/column when known, the value and what was
/// expected.
class InputError : public Error {
public:
  /// line and column are 1-based; 0 means unknown.
  InputError(const std::string& file, int line, int column, const std::string& what);
  explicit InputError(const std::string& what) : Error(ExitCode::input, what) {}
};

class GeometryError : public Error {
public:
  explicit GeometryError(const std::string& what) : Error(ExitCode::geometry, what) {}
};

class IoError : public Error {
public:
  explicit IoError(const std::string& what) : Error(ExitCode::io, what) {}
};

class NumericalError : public Error {
public:
  explicit NumericalError(const std::string& what) : Error(ExitCode::numerical, what) {}
};

}  // namespace gerosim
