#pragma once
// RAMPMERGE_ASAN is 1 in a build under AddressSanitizer (or another sanitizer with its own
// malloc): gcc says so with __SANITIZE_ADDRESS__, clang only through __has_feature.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RAMPMERGE_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define RAMPMERGE_ASAN 1
#endif
#endif
