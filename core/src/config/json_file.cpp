// json_file.cpp - the one reader of JSON that people write (see hsdpm/config/json_file.hpp).
//
// nlohmann's DOM parser keeps the last of two equal keys and reports no positions except in a
// syntax error, so the document is built through its SAX interface: a handler that forwards to the
// library's own DOM builder, keeps the key path of the value being read and the set of keys of
// every open object, and an input iterator that publishes how far the lexer has read (the
// position of each event).
#include "hsdpm/config/json_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <utility>

namespace hsdpm::config {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxFileBytes = std::size_t{64} << 20;  // the paper's largest case is 3 kB
constexpr std::size_t kMaxDepth = 256;  // far beyond any case; keeps recursive dump()s off the stack's end

// A char pointer that records how far it has been advanced: the lexer reads its input one
// character at a time through it, so `*furthest` is the offset of the next character to read.
struct CountingIterator {
  using iterator_category = std::input_iterator_tag;
  using value_type = char;
  using difference_type = std::ptrdiff_t;
  using pointer = const char*;
  using reference = const char&;

  const char* at;
  const char** furthest;

  reference operator*() const { return *at; }
  CountingIterator& operator++() {
    ++at;
    *furthest = at;
    return *this;
  }
  CountingIterator operator++(int) {
    CountingIterator before = *this;
    ++*this;
    return before;
  }
  bool operator==(const CountingIterator& other) const { return at == other.at; }
  bool operator!=(const CountingIterator& other) const { return at != other.at; }
};

// Offsets of line starts, to turn an offset into line:column (both from 1).
class LineTable {
 public:
  explicit LineTable(const std::string& text) {
    starts_.push_back(0);
    for (std::size_t i = 0; i < text.size(); ++i)
      if (text[i] == '\n') starts_.push_back(i + 1);
  }
  std::pair<std::size_t, std::size_t> at(std::size_t offset) const {
    const auto it = std::upper_bound(starts_.begin(), starts_.end(), offset);
    const std::size_t line = static_cast<std::size_t>(it - starts_.begin());
    return {line, offset - starts_[line - 1] + 1};
  }

 private:
  std::vector<std::size_t> starts_;
};

template <class Json>
class Reader {
 public:
  using number_integer_t = typename Json::number_integer_t;
  using number_unsigned_t = typename Json::number_unsigned_t;
  using number_float_t = typename Json::number_float_t;
  using string_t = typename Json::string_t;
  using binary_t = typename Json::binary_t;

  Reader(Json& root, const std::string& text, const std::string& source, const char** cursor,
         SourceLines* lines)
      : dom_(root, /*allow_exceptions=*/false), text_(text), table_(text), source_(source), cursor_(cursor),
        lines_(lines) {}

  bool null() { return value() && dom_.null(); }
  bool boolean(bool b) { return value() && dom_.boolean(b); }
  bool number_integer(number_integer_t n) { return value() && dom_.number_integer(n); }
  bool number_unsigned(number_unsigned_t n) { return value() && dom_.number_unsigned(n); }
  bool number_float(number_float_t x, const string_t& s) { return value() && dom_.number_float(x, s); }
  bool string(string_t& s) { return value() && dom_.string(s); }
  bool binary(binary_t& b) { return value() && dom_.binary(b); }
  bool start_object(std::size_t n) { return open(false) && dom_.start_object(n); }
  bool start_array(std::size_t n) { return open(true) && dom_.start_array(n); }
  bool end_object() {
    frames_.pop_back();
    return dom_.end_object();
  }
  bool end_array() {
    frames_.pop_back();
    return dom_.end_array();
  }

  bool key(string_t& name) {
    Frame& frame = frames_.back();
    // The lexer has just read the key's closing quote; its opening quote is the last unescaped one
    // before.
    std::size_t end = offset();
    std::size_t start = end >= 2 ? end - 2 : 0;
    while (start > 0) {
      if (text_[start] == '"') {
        std::size_t slashes = 0;
        while (start > slashes && text_[start - 1 - slashes] == '\\') ++slashes;
        if (slashes % 2 == 0) break;
      }
      --start;
    }
    const auto [line, column] = table_.at(start);
    frame.key_path = schema::child_path(frame.path, name);
    const auto [seen, inserted] = frame.keys.emplace(name, line);
    if (!inserted) {
      duplicates_.push_back(where(line, column) + frame.key_path + ": key given twice (first at line " +
                            std::to_string(seen->second) +
                            "); a JSON object's keys must be unique, or only one of the values would be used");
    }
    return dom_.key(name);
  }

  bool parse_error(std::size_t position, const std::string& last_token, const nlohmann::detail::exception& e) {
    if (e.id == 406) {  // out_of_range: number overflow
      const std::size_t start = position >= last_token.size() ? position - last_token.size() : 0;
      const auto [line, column] = table_.at(start);
      error_ = where(line, column) + "the number " + last_token +
               " is too large (a double holds at most 1.8e308 in magnitude)";
      syntax_ = false;
      return false;
    }
    // nlohmann: "[json.exception.parse_error.101] parse error at line L, column C: reason"
    std::string what = e.what();
    std::string at = source_;
    const std::size_t line_at = what.find("at line ");
    const std::size_t colon = line_at == std::string::npos ? std::string::npos : what.find(": ", line_at);
    if (colon != std::string::npos) {
      const std::string lc = what.substr(line_at + 8, colon - line_at - 8);  // "L, column C"
      const std::size_t comma = lc.find(", column ");
      if (comma != std::string::npos) at += ":" + lc.substr(0, comma) + ":" + lc.substr(comma + 9);
      what = what.substr(colon + 2);
    }
    error_ = at + ": JSON syntax error: " + what;
    syntax_ = true;
    return false;
  }

  // Throws what the parse found, if anything.
  void finish() const {
    if (!error_.empty()) {
      if (syntax_) throw JsonSyntaxError(error_);
      throw InputError(error_);
    }
    if (duplicates_.empty()) return;
    std::string message;
    for (const auto& d : duplicates_) message += (message.empty() ? "" : "\n") + d;
    throw InputError(message);
  }

 private:
  struct Frame {
    bool array = false;
    std::size_t next_index = 0;
    std::string path;
    std::string key_path;                     // of the value after the last key (objects)
    std::map<std::string, std::size_t> keys;  // key -> line (objects)
  };

  std::size_t offset() const { return static_cast<std::size_t>(*cursor_ - text_.data()); }

  std::string where(std::size_t line, std::size_t column) const {
    return source_ + ":" + std::to_string(line) + ":" + std::to_string(column) + ": ";
  }

  // The key path of the value that starts now, recorded in lines_.
  std::string path_of_next_value() {
    std::string path;
    if (!frames_.empty()) {
      Frame& frame = frames_.back();
      path = frame.array ? schema::item_path(frame.path, frame.next_index++) : frame.key_path;
    }
    // A scalar's event comes after the lexer read one character past it: the value started before.
    if (lines_ != nullptr) lines_->emplace(path, table_.at(offset() > 0 ? offset() - 1 : 0).first);
    return path;
  }

  bool value() {
    path_of_next_value();
    return true;
  }

  bool open(bool array) {
    if (frames_.size() >= kMaxDepth) {
      const auto [line, column] = table_.at(offset() > 0 ? offset() - 1 : 0);
      error_ = where(line, column) + "nested deeper than " + std::to_string(kMaxDepth) + " levels";
      syntax_ = false;
      return false;
    }
    Frame frame;
    frame.array = array;
    frame.path = path_of_next_value();
    frames_.push_back(std::move(frame));
    return true;
  }

  nlohmann::detail::json_sax_dom_parser<Json> dom_;
  const std::string& text_;
  LineTable table_;
  std::string source_;
  const char** cursor_;
  SourceLines* lines_;
  std::vector<Frame> frames_;
  std::vector<std::string> duplicates_;
  std::string error_;
  bool syntax_ = false;
};

}  // namespace

template <class Json>
Json parse_json_text(const std::string& text, const std::string& source, SourceLines* lines) {
  Json root;
  const char* cursor = text.data();
  Reader<Json> reader(root, text, source, &cursor, lines);
  CountingIterator first{text.data(), &cursor};
  CountingIterator last{text.data() + text.size(), &cursor};
  Json::sax_parse(first, last, &reader);
  reader.finish();
  return root;
}

template <class Json>
Json read_json_file(const fs::path& file, const std::string& what, SourceLines* lines) {
  std::error_code error;
  if (fs::is_directory(file, error)) {
    throw InputError(file.string() + ": is a directory, expected a " + what + " (JSON)");
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    const int reason = errno;
    if (!fs::exists(file, error)) throw InputError(file.string() + ": cannot open the " + what + " (no such file)");
    throw InputError(file.string() + ": cannot read the " + what + ": " + std::strerror(reason));
  }
  // Read in chunks up to a bound: a device such as /dev/zero would otherwise be read forever (a
  // pipe or /dev/stdin is fine: `hsdpm validate <(...)`).
  std::string text;
  char chunk[65536];
  while (in.read(chunk, sizeof chunk) || in.gcount() > 0) {
    text.append(chunk, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxFileBytes) {
      throw InputError(file.string() + ": more than " + std::to_string(kMaxFileBytes >> 20) +
                       " MiB: too large for a " + what);
    }
  }
  if (in.bad()) throw InputError(file.string() + ": cannot read the " + what + ": " + std::strerror(errno));
  return parse_json_text<Json>(text, file.string(), lines);
}

void sort_in_document_order(std::vector<schema::Issue>& issues, const SourceLines& lines) {
  constexpr std::size_t kNowhere = static_cast<std::size_t>(-1);
  auto line_of = [&](std::string path) {
    while (true) {
      const auto it = lines.find(path);
      if (it != lines.end()) return it->second;
      if (path.empty()) return kNowhere;
      if (path == "(top level)") {  // the document itself, as item paths name it
        path.clear();
        continue;
      }
      // The enclosing value: drop the last ".key" or "[i]"; a top-level key the document lacks
      // has none.
      const std::size_t cut = path.find_last_of(".[");
      if (cut == std::string::npos) return kNowhere;
      path.erase(cut);
    }
  };
  std::vector<std::pair<std::size_t, schema::Issue>> keyed;
  for (auto& issue : issues) keyed.emplace_back(line_of(issue.path), std::move(issue));
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  issues.clear();
  for (auto& [line, issue] : keyed) issues.push_back(std::move(issue));
}

template nlohmann::json parse_json_text<nlohmann::json>(const std::string&, const std::string&, SourceLines*);
template nlohmann::ordered_json parse_json_text<nlohmann::ordered_json>(const std::string&, const std::string&,
                                                                        SourceLines*);
template nlohmann::json read_json_file<nlohmann::json>(const fs::path&, const std::string&, SourceLines*);
template nlohmann::ordered_json read_json_file<nlohmann::ordered_json>(const fs::path&, const std::string&,
                                                                       SourceLines*);

}  // namespace hsdpm::config
