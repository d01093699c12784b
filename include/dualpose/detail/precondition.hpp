#pragma once
/// @file detail/precondition.hpp
/// DUALPOSE_PRECONDITION(condition, message) checks a function's documented precondition (its
/// `@pre`) in debug builds, like assert: active when NDEBUG is not defined, compiled out otherwise
/// (Release builds, hence every hot path the service runs). A violated precondition is a bug in
/// the caller, not bad input: input is validated before it reaches the core (client/json, the
/// configuration, BodyIntegrator::push), and the core itself never reports through these.
///
/// The check is one branch marked unlikely; the report is a cold, out-of-line function that does
/// what a failed assert does: one line on stderr (condition, message, function, file and line),
/// then std::abort().
///
/// Conventions of the checks in this library: they test structure (a unit quaternion, a range,
/// a non-zero divisor), not finiteness. NaN passes every one of them (they are written as
/// `!(violation)`), and the pose checks let any non-finite value through: such a value is not a
/// precondition violation but propagates, and the callers that validate (IntegratorConfig::validate,
/// BodyIntegrator::push) report it. Tolerances are loose
/// (kPreconditionTolerance), well above rounding and above what the input decoders accept, so a
/// check fails only for a value that was never made valid.

#include <cstdio>
#include <cstdlib>

namespace dualpose::detail {

/// How far a value may be from the structure a precondition asks for (a unit norm, orthogonal
/// parts): looser than the input tolerance of the decoders (1e-6) and far above rounding.
inline constexpr double kPreconditionTolerance = 1e-5;

/// Reports a failed precondition and aborts. Not for direct use: see DUALPOSE_PRECONDITION.
/// @param condition the failed condition's source text
/// @param message what the caller should have ensured
/// @param function the function whose precondition failed
/// @param file, line where the check is
[[noreturn, gnu::cold, gnu::noinline]] inline void precondition_failed(const char* condition, const char* message,
                                                                       const char* function, const char* file,
                                                                       int line) noexcept {
  std::fprintf(stderr, "%s:%d: %s: dualpose precondition failed: %s (%s)\n", file, line, function, condition, message);
  std::abort();
}

}  // namespace dualpose::detail

#if defined(__GNUC__) || defined(__clang__)
#define DUALPOSE_DETAIL_UNLIKELY(x) __builtin_expect(static_cast<bool>(x), 0)
#else
#define DUALPOSE_DETAIL_UNLIKELY(x) static_cast<bool>(x)
#endif

#ifdef NDEBUG
#define DUALPOSE_PRECONDITION(condition, message) static_cast<void>(0)
#else
#define DUALPOSE_PRECONDITION(condition, message)                                                                   \
  (DUALPOSE_DETAIL_UNLIKELY(!(condition))                                                                           \
       ? ::dualpose::detail::precondition_failed(#condition, message, static_cast<const char*>(__func__), __FILE__, \
                                                 __LINE__)                                                          \
       : static_cast<void>(0))
#endif
