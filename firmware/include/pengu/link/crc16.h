// CRC-16/CCITT-FALSE (hand-written runtime of the wire protocol).
//
// poly 0x1021, init 0xFFFF, no input/output reflection, no final xor.
// Check value: crc16("123456789") == 0x29B1 (the CRC catalogue, "CRC-16/IBM-3740",
// alias CCITT-FALSE; tests/protocol/test_proto_known_answers.py pins it).
// Nibble table: 32 bytes of flash, two lookups per byte; constexpr, no heap.
#pragma once
#include <cstddef>
#include <cstdint>

namespace pengu {
namespace link {

constexpr uint16_t kCrc16Init = 0xFFFFu;

namespace detail {
constexpr uint16_t kCrcNibble[16] = {
    0x0000, 0x1021, 0x2042, 0x3063, 0x4084, 0x50A5, 0x60C6, 0x70E7,
    0x8108, 0x9129, 0xA14A, 0xB16B, 0xC18C, 0xD1AD, 0xE1CE, 0xF1EF,
};
}  // namespace detail

// Update `crc` with one byte.
constexpr uint16_t crc16_update(uint16_t crc, uint8_t b) {
    crc = static_cast<uint16_t>((crc << 4) ^ detail::kCrcNibble[((crc >> 12) ^ (b >> 4)) & 0x0Fu]);
    crc = static_cast<uint16_t>((crc << 4) ^ detail::kCrcNibble[((crc >> 12) ^ (b & 0x0Fu)) & 0x0Fu]);
    return crc;
}

// CRC of `n` bytes at `p`, continuing from `crc` (default: a fresh CRC).
constexpr uint16_t crc16(const uint8_t* p, size_t n, uint16_t crc = kCrc16Init) {
    for (size_t i = 0; i < n; ++i) crc = crc16_update(crc, p[i]);
    return crc;
}

// Continue a CRC over the 4 little-endian bytes of a u32 (the schema hash).
constexpr uint16_t crc16_u32le(uint32_t v, uint16_t crc) {
    crc = crc16_update(crc, static_cast<uint8_t>(v & 0xFFu));
    crc = crc16_update(crc, static_cast<uint8_t>((v >> 8) & 0xFFu));
    crc = crc16_update(crc, static_cast<uint8_t>((v >> 16) & 0xFFu));
    crc = crc16_update(crc, static_cast<uint8_t>(v >> 24));
    return crc;
}

namespace detail {
constexpr uint8_t kCheckInput[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
}
static_assert(crc16(detail::kCheckInput, 9) == 0x29B1u, "CRC-16/CCITT-FALSE check value");

}  // namespace link
}  // namespace pengu
