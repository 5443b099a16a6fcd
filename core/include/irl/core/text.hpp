#pragma once
/// \file
/// A fixed-capacity text buffer for reports on targets without printf: integers, exact
/// hexadecimal bit patterns of doubles (for bit-for-bit comparison between targets) and short
/// decimal renderings. Appending past the capacity truncates and sets `truncated()`.

#include <bit>
#include <cstddef>
#include <cstdint>

namespace irl {

template <std::size_t kCapacity>
class TextBuffer {
 public:
  static_assert(kCapacity >= 2, "a TextBuffer needs room for one character and the terminator");

  TextBuffer& Append(const char* text) {
    for (; *text != '\0'; ++text) Put(*text);
    return *this;
  }
  TextBuffer& Append(char c) {
    Put(c);
    return *this;
  }
  TextBuffer& AppendInt(std::int64_t value) {
    std::uint64_t magnitude = value < 0 ? 0 - static_cast<std::uint64_t>(value) : static_cast<std::uint64_t>(value);
    if (value < 0) Put('-');
    return AppendUnsigned(magnitude);
  }
  TextBuffer& AppendUnsigned(std::uint64_t value) {
    char digits[20];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + value % 10);
      value /= 10;
    } while (value != 0);
    while (n > 0) Put(digits[--n]);
    return *this;
  }
  /// 0x followed by 16 hexadecimal digits of the IEEE-754 bit pattern.
  TextBuffer& AppendHexBits(double value) {
    const auto bits = std::bit_cast<std::uint64_t>(value);
    Put('0');
    Put('x');
    for (int shift = 60; shift >= 0; shift -= 4) {
      Put("0123456789abcdef"[(bits >> shift) & 0xF]);
    }
    return *this;
  }
  /// Fixed-point rendering with `decimals` digits (0 to 9), for people; not exact. Magnitudes
  /// above 1e18 print as "inf"; large ones get fewer decimals, as many as 64 bits hold.
  TextBuffer& AppendFixed(double value, int decimals) {
    if (value != value) return Append("nan");
    if (value < 0) {
      Put('-');
      value = -value;
    }
    if (value > 1e18) return Append("inf");
    if (decimals > 9) decimals = 9;
    if (decimals < 0) decimals = 0;
    std::uint64_t scale = 1;
    for (int i = 0; i < decimals; ++i) scale *= 10;
    // value * scale + 0.5 must be below 2^64 (about 1.8e19) for the conversion to be defined.
    while (scale > 1 && value * static_cast<double>(scale) >= 1.8e19) scale /= 10;
    const auto scaled = static_cast<std::uint64_t>(value * static_cast<double>(scale) + 0.5);
    AppendUnsigned(scaled / scale);
    if (scale > 1) {
      Put('.');
      std::uint64_t fraction = scaled % scale;
      for (std::uint64_t div = scale / 10; div > 0; div /= 10) {
        Put(static_cast<char>('0' + fraction / div));
        fraction %= div;
      }
    }
    return *this;
  }

  void Clear() {
    size_ = 0;
    truncated_ = false;
    data_[0] = '\0';
  }
  [[nodiscard]] const char* c_str() const { return data_; }
  [[nodiscard]] std::size_t size() const { return size_; }
  [[nodiscard]] bool truncated() const { return truncated_; }

 private:
  void Put(char c) {
    if (size_ + 1 >= kCapacity) {
      truncated_ = true;
      return;
    }
    data_[size_++] = c;
    data_[size_] = '\0';
  }

  char data_[kCapacity]{};
  std::size_t size_ = 0;
  bool truncated_ = false;
};

}  // namespace irl
