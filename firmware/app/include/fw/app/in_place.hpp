// Storing a function's result in an existing object without a temporary.
#pragma once

#include <new>
#include <type_traits>

namespace fw::app {

/// dst = make(), with the result constructed in dst itself: the prvalue make() returns
/// initialises the object placed at &dst (guaranteed copy elision, C++17), where an
/// assignment would construct it in a temporary and copy it into dst. For the node's stored
/// controller outputs, whose step functions return one named object (NRVO), this is the
/// difference between building the output once and building it plus copying it.
/// T is trivially destructible, so ending dst's lifetime needs no destructor call.
template <class T, class F>
inline void construct_in_place(T& dst, F&& make) {
  static_assert(std::is_trivially_destructible_v<T>, "construct_in_place: T must be trivially destructible");
  static_assert(std::is_same_v<std::remove_cv_t<decltype(make())>, T>, "construct_in_place: make() must return a T");
  ::new (static_cast<void*>(&dst)) T(make());
}

}  // namespace fw::app
