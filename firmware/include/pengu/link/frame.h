// Frames of the Pengu wire protocol: a byte-at-a-time parser and a writer.
// Hand-written runtime (the per-message code is generated into protocol_gen.h).
//
//   frame = COBS(body) 0x00
//   body  = msg_id:u8 seq:u16le payload crc:u16le
//   crc   = CRC-16/CCITT-FALSE over msg_id..payload, continued over the 4 LE
//           bytes of the schema hash, except for handshake ids (hello 0, info 1).
//
// Fixed buffers, no heap, no exceptions. The Python twin is
// host/pengu/protocol/framing.py (StreamParser); both count the same way:
//
// For each chunk ended by 0x00 (empty chunks, e.g. a flood of zeros, are ignored):
//   1. oversize        decoded body over kMaxBody (rest skipped up to the next 0x00)
//   2. cobs_errors     the last COBS block is cut short by the delimiter
//   3. runts           body under 5 bytes
//   4. crc_errors      CRC mismatch (a non-handshake frame of another schema lands here)
//   5. unknown_id      CRC fine, id not in this schema
//   6. length_errors   payload size differs from the message's -- except a
//                      handshake frame whose frozen prefix names another schema
//                      hash: delivered whatever its length, counted in
//                      schema_mismatch, Frame::foreign_schema set
//   7. delivered       frames++; lost_frames += (seq - expected) mod 65536 when
//                      that gap is < 32768 (a larger one, or any handshake frame,
//                      restarts the count)
//
// Usage (firmware main loop):
//   pengu::link::FrameParser rx;            // our schema hash
//   while (port.available()) if (rx.feed(port.read())) handle(rx.frame());
//   pengu::link::FrameWriter tx;            // owns the outgoing seq
//   uint8_t buf[pengu::link::kMaxFrame];
//   size_t n = tx.write(telemetry_msg, buf, sizeof buf);   // 0 if it does not fit
#pragma once
#include <cstddef>
#include <cstdint>

#include "pengu/link/bytes.h"
#include "pengu/link/cobs.h"
#include "pengu/link/crc16.h"
#include "pengu/protocol_gen.h"

namespace pengu {
namespace link {

constexpr size_t kMinBody = proto::kHeaderSize + proto::kCrcSize;
constexpr size_t kMaxBody = proto::kHeaderSize + proto::kMaxPayload + proto::kCrcSize;
// Largest frame on the wire, delimiter included.
constexpr size_t kMaxFrame = cobs_max_encoded(kMaxBody) + 1;

// Counter names are shared with the Python LinkCounters.
struct LinkCounters {
    uint32_t frames = 0;           // valid frames delivered
    uint32_t oversize = 0;         // body over kMaxBody
    uint32_t cobs_errors = 0;      // last COBS block cut short
    uint32_t runts = 0;            // body under kMinBody
    uint32_t crc_errors = 0;       // CRC mismatch (includes frames of another schema)
    uint32_t unknown_id = 0;       // valid CRC, id not in the schema
    uint32_t length_errors = 0;    // payload size differs from the message's
    uint32_t schema_mismatch = 0;  // handshake frames naming another schema (delivered)
    uint32_t lost_frames = 0;      // frames missing from seq gaps

    // Frames dropped for any reason (what telemetry.rx_errors reports).
    uint32_t rx_errors() const {
        return oversize + cobs_errors + runts + crc_errors + unknown_id + length_errors;
    }
};

// A delivered frame. `payload` points into the parser and stays valid until
// the next feed().
struct Frame {
    uint8_t msg_id = 0;
    uint16_t seq = 0;
    const uint8_t* payload = nullptr;
    size_t len = 0;
    bool foreign_schema = false;  // handshake frame naming another schema hash
    uint16_t peer_version = 0;    // handshake frames: the frozen prefix
    uint32_t peer_hash = 0;
};

// CRC of a frame body's first `n` bytes (id, seq, payload) as sent on the wire.
inline uint16_t frame_crc(const uint8_t* body, size_t n, uint32_t schema_hash) {
    uint16_t crc = crc16(body, n);
    if (n > 0 && !proto::is_handshake(body[0])) crc = crc16_u32le(schema_hash, crc);
    return crc;
}

// Read (protocol_version, schema_hash) from a handshake payload's frozen prefix.
inline bool peek_handshake(const uint8_t* payload, size_t len, uint16_t& version, uint32_t& hash) {
    if (len < proto::kHandshakePrefixSize) return false;
    const uint8_t* p = payload;
    version = wire::get_u16(p);
    hash = wire::get_u32(p);
    return true;
}

class FrameParser {
public:
    explicit FrameParser(uint32_t schema_hash = proto::kSchemaHash) : hash_(schema_hash) {}

    // Feed one received byte. Returns true when this byte completes a valid
    // frame; frame() then holds it until the next feed().
    bool feed(uint8_t b) {
        if (b != 0) {
            if (overflow_) return false;
            if (remaining_ == 0) {  // a code byte
                if (have_code_ && prev_code_ != 0xFF) push(0);
                have_code_ = true;
                prev_code_ = b;
                remaining_ = static_cast<uint8_t>(b - 1u);
            } else {
                push(b);
                --remaining_;
            }
            return false;
        }
        const bool ok = end_chunk();
        len_ = 0;
        remaining_ = 0;
        prev_code_ = 0xFF;
        have_code_ = false;
        overflow_ = false;
        return ok;
    }

    // Feed `n` bytes; calls on_frame(const Frame&) for each valid frame.
    // Returns the number of frames delivered.
    template <class OnFrame>
    size_t feed(const uint8_t* p, size_t n, OnFrame&& on_frame) {
        size_t count = 0;
        for (size_t i = 0; i < n; ++i) {
            if (feed(p[i])) {
                on_frame(frame_);
                ++count;
            }
        }
        return count;
    }

    const Frame& frame() const { return frame_; }
    const LinkCounters& counters() const { return counters_; }
    void reset_counters() { counters_ = LinkCounters(); }
    uint32_t schema_hash() const { return hash_; }

    // Forget a partial frame and the seq history (counters stay).
    void reset() {
        len_ = 0;
        remaining_ = 0;
        prev_code_ = 0xFF;
        have_code_ = false;
        overflow_ = false;
        have_seq_ = false;
    }

private:
    void push(uint8_t v) {
        if (len_ >= kMaxBody) {
            overflow_ = true;
            return;
        }
        buf_[len_++] = v;
    }

    bool end_chunk() {
        if (overflow_) {
            ++counters_.oversize;
            return false;
        }
        if (!have_code_) return false;  // empty chunk: a lone delimiter
        if (remaining_ != 0) {
            ++counters_.cobs_errors;
            return false;
        }
        if (len_ < kMinBody) {
            ++counters_.runts;
            return false;
        }
        const size_t body_n = len_ - proto::kCrcSize;
        const uint16_t got = static_cast<uint16_t>(buf_[body_n] | (buf_[body_n + 1] << 8));
        if (frame_crc(buf_, body_n, hash_) != got) {
            ++counters_.crc_errors;
            return false;
        }
        const uint8_t id = buf_[0];
        const int size = proto::payload_size(id);
        if (size < 0) {
            ++counters_.unknown_id;
            return false;
        }
        const uint8_t* payload = buf_ + proto::kHeaderSize;
        const size_t plen = body_n - proto::kHeaderSize;
        Frame f;
        f.msg_id = id;
        f.seq = static_cast<uint16_t>(buf_[1] | (buf_[2] << 8));
        f.payload = payload;
        f.len = plen;
        const bool handshake = proto::is_handshake(id);
        if (handshake && peek_handshake(payload, plen, f.peer_version, f.peer_hash)) {
            f.foreign_schema = f.peer_hash != hash_;
        }
        if (plen != static_cast<size_t>(size) && !f.foreign_schema) {
            ++counters_.length_errors;
            return false;
        }
        if (f.foreign_schema) ++counters_.schema_mismatch;
        if (!handshake && have_seq_) {
            const uint16_t gap = static_cast<uint16_t>(f.seq - expect_seq_);
            if (gap < 0x8000u) counters_.lost_frames += gap;
        }
        have_seq_ = true;
        expect_seq_ = static_cast<uint16_t>(f.seq + 1u);
        ++counters_.frames;
        frame_ = f;
        return true;
    }

    uint32_t hash_;
    uint8_t buf_[kMaxBody] = {};
    size_t len_ = 0;
    uint8_t remaining_ = 0;   // data bytes left in the current COBS block
    uint8_t prev_code_ = 0xFF;
    bool have_code_ = false;  // the current chunk has started
    bool overflow_ = false;
    bool have_seq_ = false;
    uint16_t expect_seq_ = 0;
    Frame frame_;
    LinkCounters counters_;
};

// Encode one frame (delimiter included) into `out`. Returns the bytes written,
// or 0 if `len` is over kMaxPayload or the frame does not fit in `cap`.
inline size_t encode_frame(uint8_t msg_id, uint16_t seq, const uint8_t* payload, size_t len,
                           uint8_t* out, size_t cap, uint32_t schema_hash = proto::kSchemaHash) {
    if (len > proto::kMaxPayload) return 0;
    uint8_t body[kMaxBody];
    uint8_t* p = body;
    wire::put_u8(p, msg_id);
    wire::put_u16(p, seq);
    for (size_t i = 0; i < len; ++i) *p++ = payload[i];
    const uint16_t crc = frame_crc(body, proto::kHeaderSize + len, schema_hash);
    wire::put_u16(p, crc);
    const size_t body_n = static_cast<size_t>(p - body);
    if (cap < 2) return 0;
    const size_t n = cobs_encode(body, body_n, out, cap - 1);
    if (n == 0) return 0;
    out[n] = 0;
    return n + 1;
}

// Encode a typed message (see protocol_gen.h) as one frame.
template <class Msg>
inline size_t encode_message(const Msg& m, uint16_t seq, uint8_t* out, size_t cap,
                             uint32_t schema_hash = proto::kSchemaHash) {
    uint8_t payload[Msg::kSize > 0 ? Msg::kSize : 1] = {};
    const size_t len = proto::encode(m, payload);
    return encode_frame(Msg::kId, seq, payload, len, out, cap, schema_hash);
}

// Owns the outgoing sequence number of one direction.
class FrameWriter {
public:
    explicit FrameWriter(uint32_t schema_hash = proto::kSchemaHash, uint16_t first_seq = 0)
        : hash_(schema_hash), seq_(first_seq) {}

    // One frame for `m` with the next seq; returns bytes written (0: did not
    // fit, and the seq is not used up).
    template <class Msg>
    size_t write(const Msg& m, uint8_t* out, size_t cap) {
        const size_t n = encode_message(m, seq_, out, cap, hash_);
        if (n > 0) ++seq_;
        return n;
    }

    uint16_t next_seq() const { return seq_; }

private:
    uint32_t hash_;
    uint16_t seq_;
};

}  // namespace link
}  // namespace pengu
