#include "engine/embedding/curl_library.h"

#include <dlfcn.h>

#include <stdexcept>
#include <string>

namespace lost3dsg {

namespace {

constexpr const char* kLibrary = "libcurl.so.4";

//! `name` in the library `handle`, as the type of `function`; throws when it is missing.
template <typename Function>
void look_up(void* handle, const char* name, Function& function) {
  void* symbol = ::dlsym(handle, name);
  if (symbol == nullptr)
    throw std::runtime_error(std::string(kLibrary) + " has no function " + name +
                             ": a libcurl older than 7.62, which the HTTP encoder needs");
  function = reinterpret_cast<Function>(symbol);
}

CurlLibrary load() {
  void* handle = ::dlopen(kLibrary, RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr)
    throw std::runtime_error(
        std::string("the HTTP encoder needs libcurl, which cannot be loaded (") + ::dlerror() +
        "); install Debian's libcurl4");
  CurlLibrary library{};
  look_up(handle, "curl_global_init", library.global_init);
  look_up(handle, "curl_easy_init", library.easy_init);
  look_up(handle, "curl_easy_cleanup", library.easy_cleanup);
  look_up(handle, "curl_easy_setopt", library.easy_setopt);
  look_up(handle, "curl_easy_perform", library.easy_perform);
  look_up(handle, "curl_easy_getinfo", library.easy_getinfo);
  look_up(handle, "curl_easy_strerror", library.easy_strerror);
  look_up(handle, "curl_slist_append", library.slist_append);
  look_up(handle, "curl_slist_free_all", library.slist_free_all);
  look_up(handle, "curl_url", library.url);
  look_up(handle, "curl_url_cleanup", library.url_cleanup);
  look_up(handle, "curl_url_set", library.url_set);
  look_up(handle, "curl_url_get", library.url_get);
  look_up(handle, "curl_free", library.free);
  library.global_init(CURL_GLOBAL_DEFAULT);
  return library;  // the library stays loaded for the process's life
}

}  // namespace

const CurlLibrary& curl() {
  static const CurlLibrary library = load();  // once, thread-safe; a failure is retried
  return library;
}

}  // namespace lost3dsg
