// The one error type at module boundaries (STYLE: one error style).
//
// An occ::Error carries the file, the field and what was expected. apps/ turns
// Kind::kBadInput into exit status 2 and everything else into exit status 1;
// no other layer decides exit codes.
#pragma once

#include <stdexcept>
#include <string>

namespace occ {

class Error : public std::runtime_error {
 public:
  enum class Kind { kBadInput, kFailure };

  Error(Kind kind, std::string file, std::string field, std::string message)
      : std::runtime_error(Compose(file, field, message)),
        kind_(kind),
        file_(std::move(file)),
        field_(std::move(field)),
        message_(std::move(message)) {}

  Kind kind() const { return kind_; }
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& message() const { return message_; }

  // The same error, now naming the file it came from (for errors raised by
  // code that only saw data, such as the MVEE of a mesh's vertices).
  Error WithFile(const std::string& file) const {
    return Error(kind_, file, field_, message_);
  }

 private:
  static std::string Compose(const std::string& file, const std::string& field,
                             const std::string& message) {
    std::string out;
    if (!file.empty()) out += file + ": ";
    if (!field.empty()) out += "field '" + field + "': ";
    return out + message;
  }

  Kind kind_;
  std::string file_;
  std::string field_;
  std::string message_;
};

inline Error BadInput(std::string file, std::string field, std::string message) {
  return Error(Error::Kind::kBadInput, std::move(file), std::move(field),
               std::move(message));
}

inline Error Failure(std::string message) {
  return Error(Error::Kind::kFailure, "", "", std::move(message));
}

}  // namespace occ
