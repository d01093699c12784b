#pragma once
/// @file detail/inline.hpp
/// DUALPOSE_HOT_INLINE marks the few small functions that one integration step is made of. GCC's
/// heuristics leave some of them out of line, and then a step's intermediate poses and dual vectors
/// go through memory between them; the step is latency-bound (each stage waits on the previous
/// one), so that round trip is a measurable part of a step (BENCHMARKS.md, "Integrator").
#if defined(__GNUC__) || defined(__clang__)
#define DUALPOSE_HOT_INLINE inline __attribute__((always_inline))
#else
#define DUALPOSE_HOT_INLINE inline
#endif
