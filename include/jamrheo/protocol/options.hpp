#pragma once
// Protocol options: every option is a key of the protocol file (TOML) and a --flag of the same
// words (t_end <-> --t-end). Values resolve in the order default < file < --flag < --set key=value.
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace jamrheo::protocol {

struct OptionSpec {
  enum class Type { kInt, kReal, kBool, kString };
  std::string key;
  Type type = Type::kReal;
  std::string default_value;  ///< as text
  double min = -1e308;        ///< allowed range (numbers), inclusive
  double max = 1e308;
  std::string units;
  std::string help;
  bool min_exclusive = false;
  /// The key defines a run: a resumed run keeps its stored value (check_resume).
  bool fixed_on_resume = false;
};

/// The flag for a key: "t_end" -> "--t-end".
std::string flag_name(const std::string& key);
/// The type of a key as the command line's help shows it: INT, FLOAT, BOOL, TEXT.
std::string type_label(OptionSpec::Type t);
/// The allowed range in words ("allowed range 1e-14 ... 0.01"); empty if unbounded.
std::string range_text(const OptionSpec& s);
/// The allowed range as an interval ("(0, 1]", "[2, 1e+07]", ">= 0"); empty if unbounded.
std::string interval_text(const OptionSpec& s);

class Options {
 public:
  explicit Options(std::string protocol, std::vector<OptionSpec> specs);

  const std::string& protocol() const { return protocol_; }
  const std::vector<OptionSpec>& specs() const { return specs_; }
  bool has(const std::string& key) const;
  /// The spec of a key; InputError naming the allowed keys if there is none.
  const OptionSpec& spec(const std::string& key) const { return spec(key, protocol_ + " options"); }
  /// Layer a TOML protocol file over the defaults. Unknown keys and wrong types are errors
  /// naming the file and key. A `[<protocol>]` table or top-level keys are both accepted.
  void load_file(const std::string& path);
  /// The same for TOML text; `path` names its origin in messages.
  void load_text(const std::string& text, const std::string& path);
  /// Set one value from text; `origin` says where it came from (for messages).
  void set(const std::string& key, const std::string& value, const std::string& origin);
  /// Parse "key=value".
  void set_assignment(const std::string& assignment, const std::string& origin);

  std::int64_t get_int(const std::string& key) const;
  double get_real(const std::string& key) const;
  bool get_bool(const std::string& key) const;
  std::string get_string(const std::string& key) const;

  /// The resolved values as a TOML document.
  std::string to_toml() const;
  const std::string& file_text() const { return file_text_; }

 private:
  const OptionSpec& spec(const std::string& key, const std::string& origin) const;
  std::string protocol_;
  std::vector<OptionSpec> specs_;
  std::map<std::string, std::string> values_;
  std::map<std::string, std::string> origins_;
  std::string file_text_;
};

}  // namespace jamrheo::protocol
