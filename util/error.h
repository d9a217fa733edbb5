// The one error type at module boundaries (STYLE: one error style).
//
// An occ::Error carries the file, the field and what was expected. apps/ turns
// Kind::kBadInput into exit status 2 and everything else into exit status 1;
// no other layer decides exit codes.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>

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
  Error WithFile(const std::string& file) const { return Error(kind_, file, field_, message_); }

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
  return Error(Error::Kind::kBadInput, std::move(file), std::move(field), std::move(message));
}

// The most bytes of a user's value that an error message quotes (README,
// Input limits).
inline constexpr size_t kMaxQuotedBytes = 80;

// A value as error messages show it: whole when at most kMaxQuotedBytes long,
// else its first kMaxQuotedBytes bytes (never cutting a UTF-8 sequence)
// followed by "... (N bytes)", so that a 50 MB value does not make a 50 MB
// message. Every message that echoes a user's value goes through this.
inline std::string ShortValue(std::string_view value) {
  if (value.size() <= kMaxQuotedBytes) return std::string(value);
  size_t cut = kMaxQuotedBytes;
  while (cut > 0 && (static_cast<unsigned char>(value[cut]) & 0xC0) == 0x80) {
    --cut;  // value[cut] continues a UTF-8 sequence: cut before its start
  }
  return std::string(value.substr(0, cut)) + "... (" + std::to_string(value.size()) + " bytes)";
}

inline Error Failure(std::string message) {
  return Error(Error::Kind::kFailure, "", "", std::move(message));
}

}  // namespace occ
