#pragma once
// Texts the server sends to clients (error messages of HTTP answers and
// WebSocket messages) carry no file system paths: the scenario loader's
// messages name the file they come from, which is right on a terminal but
// tells any browser where the project lives. strip_paths keeps a path's
// file name and drops the folders before it; the folders a server knows to
// be its own (the project root, a replay folder, the working directory, the
// home folder) are dropped wherever they appear, also when no file name
// follows them.

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace seabed::web {

// `text` with each path-like run (two or more segments joined by '/', the
// last with an extension, e.g. "/home/me/seabed/assets/scenarios/pick.json"
// or "assets/scenarios/pick.json") cut to its last segment ("pick.json"),
// and each of `folders` (absolute, as given) removed with the separator
// after it; a folder named alone becomes its last segment. JSON pointers
// (no extension on their last segment: "/control/contact_threshold_N") and
// URL routes stay as they are.
std::string strip_paths(std::string_view text, const std::vector<std::string>& folders);

// The folders of this server process (its root, a replay folder, the working
// and the home folder): set once at start-up, before the server's threads
// and clients exist, and only read after that.
void set_server_folders(std::vector<std::string> folders);

// What a client sent, as an error text or a log line may repeat it: at
// most `max` bytes, cut between UTF-8 characters, then "..." when cut.
std::string clip_echo(std::string_view text, std::size_t max = 80);

// A text bounded for a client or a log: each run of more than 80
// non-blank bytes (an echoed value, path or name) cut by clip_echo, and
// the whole at most 1000 bytes. The scenario loader's messages repeat a
// --set value in full; a client can send 64 KiB of one.
std::string bound_echoes(std::string_view text);

// An error text as a client may see it: strip_paths with the server's
// folders, then bound_echoes.
std::string for_clients(std::string_view text);

}  // namespace seabed::web
