#pragma once

#include <cstddef>
#include <type_traits>
#include <vector>

namespace sqgrasp {

/// A non-owning view of `size` contiguous elements (C++20's std::span, as
/// much of it as sqgrasp needs). It lets the pipeline read a caller's arrays
/// without copying them: a std::vector, or memory laid out the same way (an
/// (N, 3) float64 array seen as N Eigen::Vector3d). The caller keeps the
/// memory alive and unchanged while the span is used.
template <typename T>
class Span {
 public:
  using element_type = T;
  using value_type = std::remove_cv_t<T>;
  using iterator = T*;

  constexpr Span() = default;
  constexpr Span(T* data, std::size_t size) : data_(data), size_(size) {}
  /// Views a whole vector (const elements from a const vector).
  template <typename U, typename Alloc,
            typename = std::enable_if_t<std::is_convertible_v<U (*)[], T (*)[]>>>
  Span(std::vector<U, Alloc>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT: implicit
  template <typename U, typename Alloc,
            typename = std::enable_if_t<std::is_convertible_v<const U (*)[], T (*)[]>>>
  Span(const std::vector<U, Alloc>& v) : data_(v.data()), size_(v.size()) {}  // NOLINT

  constexpr T* data() const { return data_; }
  constexpr std::size_t size() const { return size_; }
  constexpr bool empty() const { return size_ == 0; }
  constexpr T& operator[](std::size_t i) const { return data_[i]; }
  constexpr T* begin() const { return data_; }
  constexpr T* end() const { return data_ + size_; }
  constexpr T& front() const { return data_[0]; }
  constexpr T& back() const { return data_[size_ - 1]; }

 private:
  T* data_ = nullptr;
  std::size_t size_ = 0;
};

}  // namespace sqgrasp
