// Row-strip parallelism over the library's threads (oneTBB), honouring
// sightline::set_num_threads(). Public so that layers above the core (the simulator's renderer)
// share the same threads.
#pragma once

#include <memory>
#include <type_traits>

namespace sightline {

class StripBody;
// What a StripBody refers to: a callable body(begin, end) other than a StripBody.
template <class F>
concept StripCallable =
    !std::is_same_v<std::remove_cvref_t<F>, StripBody> && std::is_invocable_v<F&, int, int>;

// A reference to a callable body(begin, end), which must outlive the call it is passed to (a lambda
// written in the call does): neither copied nor allocated, so that a frame's parallel stages make
// no heap allocation (a std::function of a lambda capturing more than two references does).
class StripBody {
 public:
  // Implicit, so that a lambda written in the call converts.
  template <StripCallable F>
  StripBody(F&& body) noexcept  // NOLINT(google-explicit-constructor)
      : body_(const_cast<void*>(static_cast<const void*>(std::addressof(body)))),
        call_([](void* b, int begin, int end) {
          (*static_cast<std::remove_reference_t<F>*>(b))(begin, end);
        }) {}
  void operator()(int begin, int end) const { call_(body_, begin, end); }

 private:
  void* body_;
  void (*call_)(void*, int, int);
};

// Calls body(begin, end) over a partition of [0, rows) into strips of at least min_rows rows, on up
// to num_threads() threads. Returns when every strip is done; the first exception thrown is
// rethrown.
void parallel_strips(int rows, int min_rows, StripBody body);

}  // namespace sightline
