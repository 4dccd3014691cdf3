// What every C entry point shares (src/capi/contactfuse_c.cpp, src/capi/pipeline_c.cpp): the
// per-thread message of cf_last_error(), exceptions mapped to statuses, and the C views of contacts
// and events.
#pragma once

#include <cstdio>
#include <new>
#include <string>
#include <string_view>

#include "contactfuse/contactfuse.h"
#include "contactfuse/core/errors.hpp"
#include "contactfuse/core/types.hpp"

namespace contactfuse::capi {

static_assert(sizeof(cf_hypothesis_type) == sizeof(int) && sizeof(cf_condensation) == sizeof(int),
              "C enums are read back as int");

inline thread_local std::string g_last_error;

/// Keeps the message for cf_last_error(). Builds it here, inside the try: out of memory for the text
/// leaves the previous message, never an exception in a C caller's frame.
template <class... Parts>
inline cf_status fail(cf_status status, const Parts&... parts) noexcept {
  try {
    std::string message;
    (message.append(std::string_view(parts)), ...);
    g_last_error.swap(message);
  } catch (...) {
    g_last_error.clear();  // never allocates
  }
  return status;
}

/// Runs f, mapping every exception to a status and a message.
template <class F>
inline cf_status guarded(F&& f) noexcept {
  try {
    return f();
  } catch (const contactfuse::FrameError& e) {
    return fail(CF_FRAME_FAILED, e.what());
  } catch (const contactfuse::InputError& e) {
    return fail(CF_INVALID_INPUT, e.what());
  } catch (const std::bad_alloc&) {
    return fail(CF_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception& e) {
    return fail(CF_INTERNAL_ERROR, e.what());
  } catch (...) {
    return fail(CF_INTERNAL_ERROR, "unknown error");
  }
}

inline cf_status null_argument(const char* function, const char* what) noexcept {
  return fail(CF_INVALID_ARGUMENT, function, ": ", what, " is NULL");
}

/// An index past the end, in the words of the function that got it.
inline cf_status out_of_range(const char* function, const char* what, std::size_t i, std::size_t count) noexcept {
  char text[96];
  std::snprintf(text, sizeof text, "%s %zu of %zu", what, i, count);
  return fail(CF_INVALID_ARGUMENT, function, ": ", text);
}

inline void fill_contact(const Contact& c, cf_contact& out) {
  for (int k = 0; k < 3; ++k) out.position_m[k] = c.position_m[k], out.force_n[k] = c.force_n[k];
  out.sigma_m = c.sigma_m, out.mass = c.mass, out.likelihood = c.likelihood;
  out.voxels = c.voxels, out.source_count = c.sources.size();
  out.has_force = c.has_force ? 1 : 0;
  out.id = c.id;
}

inline void fill_event(const ContactEvent& e, cf_event& out) {
  out.event = static_cast<cf_event_type>(static_cast<int>(e.event));  // same numbering
  out.id = e.id;
  for (int k = 0; k < 3; ++k) out.position_m[k] = e.position_m[k];
  out.likelihood = e.likelihood;
  out.source_count = e.sources.size();
}

}  // namespace contactfuse::capi
