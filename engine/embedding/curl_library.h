// engine/embedding/curl_library.h: libcurl, loaded when the HTTP encoder first needs it (internal
// to engine/embedding). Loading libcurl and the ~25 libraries it needs (TLS, LDAP, SSH, ...)
// cost every start of `lost3dsg` about 13 ms, though only a configured embedding server uses it;
// so the program is not linked with it, and its functions are looked up in libcurl.so.4 (the
// soname of libcurl's stable ABI since 2006) on first use. The headers are libcurl's own.
// Errors: std::runtime_error naming the library when it cannot be loaded or lacks a function.
// Thread safety: curl() may be called from any thread; the library is loaded once.
#pragma once

#include <curl/curl.h>

namespace lost3dsg {

//! The libcurl functions the HTTP encoder calls, with libcurl's own signatures.
struct CurlLibrary {
  CURLcode (*global_init)(long flags);
  CURL* (*easy_init)();
  void (*easy_cleanup)(CURL* handle);
  CURLcode (*easy_setopt)(CURL* handle, CURLoption option, ...);
  CURLcode (*easy_perform)(CURL* handle);
  CURLcode (*easy_getinfo)(CURL* handle, CURLINFO info, ...);
  const char* (*easy_strerror)(CURLcode code);
  curl_slist* (*slist_append)(curl_slist* list, const char* text);
  void (*slist_free_all)(curl_slist* list);
  CURLU* (*url)();
  void (*url_cleanup)(CURLU* handle);
  CURLUcode (*url_set)(CURLU* handle, CURLUPart part, const char* content, unsigned int flags);
  CURLUcode (*url_get)(const CURLU* handle, CURLUPart part, char** content, unsigned int flags);
  void (*free)(void* pointer);
};

//! libcurl, loaded and initialised (curl_global_init) on the first call.
const CurlLibrary& curl();

}  // namespace lost3dsg
