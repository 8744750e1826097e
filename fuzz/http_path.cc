// The HTTP request's text as the server's own code sees it: the URL path
// (already percent-decoded by httplib) through StaticFiles::resolve with the
// source tree as root, and mime_type of what it finds (which must lie inside
// a mount: checked here); the same bytes as a request head through
// check_content_length (web/http_guard.h) with the server's limits; and the
// echo clipping of refusals (clip_echo, bound_echoes, for_clients). None of
// these throws on any input: any exception or sanitizer report is a finding.

#include <cstdlib>
#include <string>

#include "fuzz/fuzz_input.h"
#include "web/browser_text.h"
#include "web/http_guard.h"
#include "web/static_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const seabed::web::StaticFiles files(SEABED_SOURCE_ROOT);
  static const seabed::web::HttpGuardConfig limits;
  const std::string text = seabed::fuzz::as_text(data, size);

  if (const auto found = files.resolve(text)) {
    bool inside = false;
    for (const seabed::web::StaticMount& mount : files.mounts()) {
      const std::string folder = mount.folder.string() + "/";
      if (found->string().rfind(folder, 0) == 0) inside = true;
    }
    if (!inside) std::abort();  // a file outside every mount: traversal
    (void)seabed::web::mime_type(*found);
  }

  int status = -1;
  const std::string why = seabed::web::check_content_length(text, limits.max_body_bytes, limits.max_headers, &status);
  if (why.empty() != (status == 0)) std::abort();  // a refusal without a status, or a status without a reason

  (void)seabed::web::clip_echo(text);
  (void)seabed::web::bound_echoes(text);
  (void)seabed::web::for_clients(text);
  return 0;
}
