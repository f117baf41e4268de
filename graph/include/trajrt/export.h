// TRAJRT_API: marks what libtrajrt.so exports (C and C++).
//
// The library is built with -fvisibility=hidden -fvisibility-inlines-hidden, so
// everything else (the graph internals, the kernels, the model-format reader, JSON,
// xsimd, Eigen) stays inside it: an embedding process with its own copies of
// those libraries cannot clash with trajrt's. One macro, on the public classes
// and functions of the installed headers only.
//
// TRAJRT_HIDDEN: the private implementation (`struct Impl`) nested in an exported class.
// A nested class inherits its enclosing class's default visibility, so without it
// every out-of-line Impl method would be exported too.
#ifndef TRAJRT_EXPORT_H
#define TRAJRT_EXPORT_H

// The C++11 spelling in C++ so that it can follow other attributes
// (class [[nodiscard]] TRAJRT_API Status).
#if defined(_WIN32)
#define TRAJRT_API
#define TRAJRT_HIDDEN
#elif defined(__cplusplus)
#define TRAJRT_API [[gnu::visibility("default")]]
#define TRAJRT_HIDDEN [[gnu::visibility("hidden")]]
#else
#define TRAJRT_API __attribute__((visibility("default")))
#endif

#endif /* TRAJRT_EXPORT_H */
