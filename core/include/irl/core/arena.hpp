#pragma once
/// \file
/// Caller-owned memory for workspaces.
///
/// Every algorithm's workspace is carved out of an `Arena`: a bump allocator over a buffer that
/// the caller owns. On a microcontroller the buffer is a static `FixedArena<kBytes>` whose size
/// is computed at compile time from the workspace's `Bytes(...)` function; on a host it is a
/// vector allocated once at start-up. The arena never calls an allocator and never frees; it
/// fails (returns an empty span) iff the request does not fit.

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <span>
#include <type_traits>

namespace irl {

/// Bytes needed for `count` objects of T, rounded up so that the next carve stays aligned.
template <class T>
[[nodiscard]] constexpr std::size_t ArenaBytes(std::size_t count) {
  constexpr std::size_t kAlign = alignof(std::max_align_t);
  const std::size_t bytes = count * sizeof(T);
  return (bytes + kAlign - 1) / kAlign * kAlign;
}

/// A bump allocator over caller memory.
class Arena {
 public:
  Arena() = default;
  Arena(std::byte* data, std::size_t size) : data_(data), size_(size) {}
  explicit Arena(std::span<std::byte> buffer) : data_(buffer.data()), size_(buffer.size()) {}

  /// Carves `count` value-initialised objects of trivial type T. Returns an empty span (and
  /// remembers the failure in `failed()`) iff they do not fit. O(count).
  template <class T>
  [[nodiscard]] std::span<T> Allocate(std::size_t count) {
    static_assert(std::is_trivially_destructible_v<T>, "arena objects are never destroyed");
    static_assert(std::is_trivially_copyable_v<T>, "arena objects are created by copying bytes");
    static_assert(alignof(T) <= alignof(std::max_align_t), "over-aligned types are not supported");
    const std::size_t bytes = ArenaBytes<T>(count);
    const std::uintptr_t base = reinterpret_cast<std::uintptr_t>(data_);
    const std::size_t pad =
        (alignof(std::max_align_t) - (base + used_) % alignof(std::max_align_t)) %
        alignof(std::max_align_t);
    if (count == 0) return {};
    if (data_ == nullptr || used_ + pad > size_ || bytes > size_ - used_ - pad) {
      failed_ = true;
      return {};
    }
    std::byte* const storage = data_ + used_ + pad;
    // Copying a value-initialised T into the buffer creates the object there: std::memcpy
    // implicitly begins the lifetime of implicit-lifetime objects in its destination (C++20,
    // [cstring.syn]), so no constructor call, allocation or placement form is involved.
    const T initial{};
    for (std::size_t i = 0; i < count; ++i) std::memcpy(storage + i * sizeof(T), &initial, sizeof(T));
    T* const first = std::launder(reinterpret_cast<T*>(storage));
    used_ += pad + bytes;
    return {first, count};
  }

  /// Forgets every carve; the memory is reused by the next ones.
  void Reset() {
    used_ = 0;
    failed_ = false;
  }

  [[nodiscard]] std::size_t used() const { return used_; }
  [[nodiscard]] std::size_t capacity() const { return size_; }
  [[nodiscard]] bool failed() const { return failed_; }

 private:
  std::byte* data_ = nullptr;
  std::size_t size_ = 0;
  std::size_t used_ = 0;
  bool failed_ = false;
};

/// A statically sized buffer with its arena; place it in static storage on a microcontroller.
template <std::size_t kBytes>
class FixedArena {
 public:
  static_assert(kBytes > 0, "a FixedArena needs at least one byte");
  FixedArena() : arena_(buffer_, kBytes) {}
  FixedArena(const FixedArena&) = delete;
  FixedArena& operator=(const FixedArena&) = delete;

  Arena& arena() { return arena_; }

 private:
  alignas(std::max_align_t) std::byte buffer_[kBytes]{};
  Arena arena_;
};

}  // namespace irl
