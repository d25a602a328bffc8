#pragma once
// The command's diagnostics on stderr: one line each, "fieldline: <text>".
//
// The text holds paths from the command line and from suite and sequence files, and messages
// from the libraries; any of them may hold a newline (a file name can). Control characters are
// escaped here, where every diagnostic passes, so no message can split into two lines.

#include <ostream>
#include <sstream>
#include <string>

namespace fieldline::cli {

/// "fieldline: " + `text` with its control characters escaped (\n, \t, \r, \xHH) + "\n".
std::string diagnostic_line(const std::string& text);

/// Collects one diagnostic with << and writes it, as diagnostic_line, when it goes out of scope
/// (at the end of the statement): `report(err) << path << ": cannot write";`.
class Diagnostic {
 public:
  explicit Diagnostic(std::ostream& err) : err_(err) {}
  Diagnostic(const Diagnostic&) = delete;
  Diagnostic& operator=(const Diagnostic&) = delete;
  ~Diagnostic() { err_ << diagnostic_line(text_.str()); }

  template <typename T>
  Diagnostic& operator<<(const T& value) {
    text_ << value;
    return *this;
  }

 private:
  std::ostream& err_;
  std::ostringstream text_;
};

/// A diagnostic on `err`; see Diagnostic.
inline Diagnostic report(std::ostream& err) { return Diagnostic(err); }

}  // namespace fieldline::cli
