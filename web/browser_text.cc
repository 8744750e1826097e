#include "web/browser_text.h"

#include <algorithm>
#include <cctype>

namespace seabed::web {
namespace {

// Characters of a path segment: what file and folder names here are made of.
bool segment_char(char c) {
  const unsigned char u = static_cast<unsigned char>(c);
  return std::isalnum(u) || c == '_' || c == '-' || c == '.' || c == '~' || c == '+' || c == '@' || u >= 0x80;
}

// The last segment has an extension: a dot, then 1 to 8 letters or digits,
// not the whole segment.
bool has_extension(std::string_view segment) {
  const std::size_t dot = segment.rfind('.');
  if (dot == std::string_view::npos || dot == 0 || dot + 1 >= segment.size() || segment.size() - dot - 1 > 8)
    return false;
  return std::all_of(segment.begin() + static_cast<std::ptrdiff_t>(dot) + 1, segment.end(),
                     [](char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; });
}

std::string last_segment(std::string_view path) {
  while (!path.empty() && path.back() == '/') path.remove_suffix(1);
  const std::size_t slash = path.rfind('/');
  return std::string(slash == std::string_view::npos ? path : path.substr(slash + 1));
}

// Removes each folder (and a '/' after it); a folder not followed by more
// of a path becomes its last segment.
std::string drop_folders(std::string text, const std::vector<std::string>& folders) {
  std::vector<std::string> sorted;
  for (const std::string& f : folders) {
    std::string g = f;
    while (g.size() > 1 && g.back() == '/') g.pop_back();
    if (g.size() > 1) sorted.push_back(g);
  }
  // Longer folders first: a replay folder inside the root goes as a whole.
  std::sort(sorted.begin(), sorted.end(), [](const std::string& a, const std::string& b) { return a.size() > b.size(); });
  for (const std::string& folder : sorted) {
    std::size_t at = 0;
    while ((at = text.find(folder, at)) != std::string::npos) {
      const std::size_t end = at + folder.size();
      if (end < text.size() && segment_char(text[end])) {
        at = end;  // a longer name that begins like the folder
        continue;
      }
      if (end < text.size() && text[end] == '/') {
        text.erase(at, folder.size() + 1);
      } else {
        const std::string name = last_segment(folder);
        text.replace(at, folder.size(), name);
        at += name.size();
      }
    }
  }
  return text;
}

std::vector<std::string>& server_folders() {
  static std::vector<std::string> folders;
  return folders;
}

}  // namespace

void set_server_folders(std::vector<std::string> folders) { server_folders() = std::move(folders); }

std::string clip_echo(std::string_view text, std::size_t max) {
  if (text.size() <= max) return std::string(text);
  std::size_t cut = max;
  // Not inside a UTF-8 character: back to the byte that starts it.
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut;
  return std::string(text.substr(0, cut)) + "...";
}

std::string bound_echoes(std::string_view text) {
  constexpr std::size_t kRun = 80, kWhole = 1000;
  std::string out;
  out.reserve(std::min(text.size(), kWhole + 3));
  std::size_t i = 0;
  while (i < text.size() && out.size() < kWhole) {
    if (std::isspace(static_cast<unsigned char>(text[i]))) {
      out += text[i++];
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && !std::isspace(static_cast<unsigned char>(text[j]))) ++j;
    out += clip_echo(text.substr(i, j - i), kRun);
    i = j;
  }
  if (i < text.size() || out.size() > kWhole) {
    out = clip_echo(out, kWhole);
    if (!out.ends_with("...")) out += "...";
  }
  return out;
}

std::string for_clients(std::string_view text) { return bound_echoes(strip_paths(text, server_folders())); }

std::string strip_paths(std::string_view input, const std::vector<std::string>& folders) {
  const std::string text = drop_folders(std::string(input), folders);
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    // A run of segments and slashes, starting at a segment or a '/' that is
    // not inside a word.
    const bool starts = (text[i] == '/' || segment_char(text[i])) && (i == 0 || !segment_char(text[i - 1]));
    if (!starts) {
      out += text[i++];
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && (segment_char(text[j]) || text[j] == '/')) ++j;
    std::string_view run(text.data() + i, j - i);
    // A sentence's full stop is no extension.
    std::size_t trimmed = run.size();
    while (trimmed > 0 && run[trimmed - 1] == '.') --trimmed;
    const std::string_view path = run.substr(0, trimmed);
    const std::size_t slashes = static_cast<std::size_t>(std::count(path.begin(), path.end(), '/'));
    const bool inner_slash = path.find('/', path.front() == '/' ? 1 : 0) != std::string_view::npos;
    // "http://evil.example" names a site, not a file: a URL stays whole.
    const bool url = i > 0 && text[i - 1] == ':' && path.starts_with("//");
    if (!url && slashes >= 1 && inner_slash && path.back() != '/' && has_extension(last_segment(path))) {
      out += last_segment(path);
      out.append(run.substr(trimmed));
    } else {
      out.append(run);
    }
    i = j;
  }
  return out;
}

}  // namespace seabed::web
