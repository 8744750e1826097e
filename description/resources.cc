#include "description/resources.h"

#include <dlfcn.h>

#include <cstdlib>
#include <string>

#include "description/input_error.h"

namespace seabed {
namespace fs = std::filesystem;
namespace {

bool holds_assets(const fs::path& folder) {
  std::error_code error;
  return fs::is_directory(folder / "assets", error);
}

fs::path find_root() {
  if (const char* dir = std::getenv("SEABED_DATA_DIR"); dir != nullptr && *dir != '\0') {
    if (!holds_assets(dir))
      throw InputError("", "SEABED_DATA_DIR",
                       std::string("\"") + dir + "\" holds no assets/ folder: expected seabed's data folder, e.g. "
                                                 "/usr/share/seabed");
    return dir;
  }
  // The file that holds this code: a shared object's path from dladdr; for
  // the main program dladdr gives argv[0] (a bare "seabed" when found on
  // PATH), so /proc/self/exe.
  Dl_info info{};
  fs::path self;
  if (::dladdr(reinterpret_cast<void*>(&find_root), &info) != 0 && info.dli_fname != nullptr &&
      fs::path(info.dli_fname).is_absolute())
    self = info.dli_fname;
  std::error_code error;
  if (self.empty()) self = fs::read_symlink("/proc/self/exe", error);
  if (!self.empty()) {
    fs::path at = fs::canonical(self, error);
    if (!error) {
      for (int up = 0; up < 6 && at.has_parent_path() && at != at.parent_path(); ++up) {
        at = at.parent_path();
        const fs::path installed = at / "share" / "seabed";
        if (holds_assets(installed)) return installed;
      }
    }
  }
  return SEABED_SOURCE_ROOT;
}

}  // namespace

const char* seabed_version() { return SEABED_VERSION; }

const fs::path& resource_root() {
  static const fs::path root = find_root();
  return root;
}

}  // namespace seabed
