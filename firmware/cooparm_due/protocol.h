/*
 * cooparm Due link protocol 1.0: CRC-32C, COBS, message codec and
 * streaming framer. Plain C99, no Arduino headers, no malloc, fixed
 * buffers. Specification: docs/protocol.md (the single source of truth).
 *
 * This file is written independently of the Rust crate crates/due-link;
 * both are tested against firmware/test_vectors/vectors.txt.
 */
#ifndef COOPARM_PROTOCOL_H
#define COOPARM_PROTOCOL_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Protocol version byte: major in the high nibble, minor in the low. */
#define CA_PROTO_MAJOR 1u
#define CA_PROTO_MINOR 0u
#define CA_PROTO_VERSION ((uint8_t)((CA_PROTO_MAJOR << 4) | CA_PROTO_MINOR))
#define CA_VERSION_MAJOR(v) ((uint8_t)((v) >> 4))
#define CA_VERSION_MINOR(v) ((uint8_t)((v)&0x0Fu))

#define CA_JOINTS 6
#define CA_HEADER_LEN 8u
#define CA_CRC_LEN 4u
#define CA_MIN_MESSAGE_LEN (CA_HEADER_LEN + CA_CRC_LEN)
#define CA_MAX_MESSAGE_LEN 64u
/* Largest COBS-encoded frame accepted, without the 0x00 delimiter. */
#define CA_MAX_FRAME_LEN (CA_MAX_MESSAGE_LEN + CA_MAX_MESSAGE_LEN / 254u + 1u)
/* Largest frame on the wire, delimiter included. */
#define CA_MAX_WIRE_LEN (CA_MAX_FRAME_LEN + 1u)

#define CA_CRC32C_CHECK 0xE3069283u

/* The byte loops of every control cycle (CRC, the COBS encoding of a
 * frame, the framer) run from SRAM on the Due: there the flash needs 4 wait
 * states at 84 MHz, and each taken branch to a code line the flash
 * controller's buffers do not hold waits for them. On ARM, the function
 * goes to section .ramfunc, which the Arduino SAM core's linker script (and
 * m3/sections.ld here) places in SRAM, copied there from flash at reset
 * like .data; noinline keeps it from being inlined back into flash code;
 * optimize("O2") compiles these loops for speed whatever the Arduino IDE's
 * flags (-Os) are. Elsewhere (the host build) it is empty. */
#if defined(__arm__) && defined(__GNUC__)
#define CA_RAMFUNC __attribute__((section(".ramfunc"), noinline, optimize("O2")))
#else
#define CA_RAMFUNC
#endif

/* The rest of the code of every control cycle (message encode and decode,
 * the state machine) runs from flash; at -Os GCC leaves the byte helpers
 * out of line and merges tails into chains of branches, each of which, on
 * the Due, waits for the flash. protocol.c and device.c therefore start
 * with CA_OPTIMIZE_FOR_SPEED: on ARM, every function after it is compiled
 * at -O2 whatever the Arduino IDE's flags are. Elsewhere it is empty. */
#if defined(__arm__) && defined(__GNUC__)
#define CA_OPTIMIZE_FOR_SPEED _Pragma("GCC optimize(\"O2\")")
#else
#define CA_OPTIMIZE_FOR_SPEED
#endif

/* Message types (header byte 1). */
enum {
    CA_MSG_HELLO = 0x01,
    CA_MSG_HELLO_ACK = 0x02,
    CA_MSG_ARM = 0x03,
    CA_MSG_DISARM = 0x04,
    CA_MSG_COMMAND = 0x05,
    CA_MSG_TELEMETRY = 0x06,
    CA_MSG_FAULT = 0x07,
    CA_MSG_PING = 0x08,
    CA_MSG_PONG = 0x09
};

/* HelloAck result codes. */
enum { CA_HELLO_ACCEPTED = 0, CA_HELLO_REFUSED_VERSION = 1 };

/* Telemetry status bits. */
#define CA_STATUS_ARMED (1u << 0)
#define CA_STATUS_HANDSHAKEN (1u << 1)
#define CA_STATUS_FAULT_LATCHED (1u << 2)
#define CA_STATUS_WATCHDOG_TRIPPED (1u << 3)
#define CA_STATUS_REJECTED (1u << 4)

/* Fault codes. */
enum {
    CA_FAULT_NONE = 0,
    CA_FAULT_LINK_WATCHDOG = 1,
    CA_FAULT_HW_WATCHDOG_RESET = 2,
    CA_FAULT_ADC_RANGE = 3,
    CA_FAULT_DRIVER = 4
};

/* Results of decoding. */
typedef enum {
    CA_OK = 0,
    CA_ERR_TOO_SHORT,
    CA_ERR_BAD_CRC,
    CA_ERR_VERSION,
    CA_ERR_UNKNOWN_TYPE,
    CA_ERR_BAD_LENGTH,
    CA_ERR_COBS,
    CA_ERR_OVERSIZE,
    CA_ERR_BUFFER
} ca_err;

typedef struct {
    uint32_t host_id;
} ca_hello;

typedef struct {
    uint8_t result;
    uint8_t fw_major, fw_minor, fw_patch;
    uint8_t joint_count, adc_bits, pwm_bits;
    uint16_t watchdog_ms;
    uint16_t max_command_rate_hz;
    uint32_t host_id;
} ca_hello_ack;

typedef struct {
    int16_t duty[CA_JOINTS];
} ca_command;

typedef struct {
    uint32_t crc_errors;
    uint32_t framing_errors;
    uint32_t length_errors;
    uint32_t seq_gaps;
    uint32_t other_errors;
} ca_counters;

typedef struct {
    uint16_t ack_seq;
    uint16_t status;
    uint8_t fault_code;
    uint16_t adc[CA_JOINTS];
    int16_t applied[CA_JOINTS];
    ca_counters counters;
} ca_telemetry;

typedef struct {
    uint8_t code;
    uint32_t detail;
} ca_fault;

typedef struct {
    uint32_t nonce;
} ca_ping; /* also Pong */

typedef struct {
    uint8_t version; /* wire byte: major << 4 | minor */
    uint8_t type;    /* CA_MSG_* */
    uint16_t seq;
    uint32_t timestamp_us;
    union {
        ca_hello hello;
        ca_hello_ack hello_ack;
        ca_command command;
        ca_telemetry telemetry;
        ca_fault fault;
        ca_ping ping; /* Ping and Pong */
    } body;
} ca_msg;

/* CRC-32C (Castagnoli, reflected, init and xorout 0xFFFFFFFF). */
uint32_t ca_crc32c(const uint8_t *data, size_t len);

/* COBS-encodes src into dst (no delimiter). Returns the encoded length,
 * or 0 if dst (cap bytes) is too small. src and dst must not overlap. */
size_t ca_cobs_encode(const uint8_t *src, size_t len, uint8_t *dst, size_t cap);

/* COBS-decodes one frame (no delimiter). CA_OK and *out_len, CA_ERR_COBS
 * for a malformed frame (empty, 0x00 inside, truncated run), CA_ERR_BUFFER
 * if dst is too small. */
ca_err ca_cobs_decode(const uint8_t *src, size_t len, uint8_t *dst, size_t cap,
                      size_t *out_len);

/* Total message length (header + payload + CRC) of a type, 0 if unknown. */
size_t ca_message_len(uint8_t type);

/* Encodes header, payload and CRC. Returns the length or 0 (unknown type,
 * buffer too small). */
size_t ca_encode(const ca_msg *m, uint8_t *buf, size_t cap);

/* Encodes a full wire frame (COBS + 0x00) in buf, without a buffer of its
 * own: the message is encoded at buf + 1 and COBS-encoded there. Returns
 * the length or 0 (unknown type, buffer too small). */
size_t ca_encode_frame(const ca_msg *m, uint8_t *buf, size_t cap);

/* Decodes one message (no COBS). Checks in order: length >= 12, CRC, major
 * version (not for Hello/HelloAck, whose layout is frozen), type, exact
 * length for the type. *out is written only on CA_OK: the header and the
 * body member of the message's type (the rest of the body is left as it
 * was). */
ca_err ca_decode(const uint8_t *buf, size_t len, ca_msg *out);

/* Decodes one COBS frame, with or without its trailing 0x00. */
ca_err ca_decode_frame(const uint8_t *frame, size_t len, ca_msg *out);

/* Streaming framer. */
typedef enum {
    CA_FRAME_NONE = 0,     /* nothing complete yet */
    CA_FRAME_READY,        /* f->out[0..out_len) holds message bytes */
    CA_FRAME_ERR_OVERSIZE, /* frame longer than CA_MAX_FRAME_LEN dropped */
    CA_FRAME_ERR_COBS      /* frame was not valid COBS */
} ca_frame_event;

/* The framer COBS-decodes each byte as it arrives, into out: a frame's
 * wire bytes are not kept. */
typedef struct {
    uint8_t out[CA_MAX_MESSAGE_LEN];
    size_t out_len;  /* bytes decoded of the frame under way; on READY, the message's */
    size_t raw_len;  /* wire bytes of the frame under way (at most CA_MAX_FRAME_LEN) */
    size_t run;      /* data bytes still due in the COBS block under way */
    bool overflow;   /* the frame under way went past CA_MAX_FRAME_LEN */
    uint32_t frames, oversize, cobs_errors;
} ca_framer;

void ca_framer_init(ca_framer *f);
/* Pushes received bytes, bytes[0..n), up to and including the delimiter
 * that completes the first frame, oversize frame or invalid frame among
 * them. Returns how many bytes it took (n if no frame ended) and the event
 * in *ev (CA_FRAME_NONE if no frame ended); push the rest, bytes[taken..n),
 * after handling the event. Empty frames (0x00 0x00) are skipped. */
size_t ca_framer_push_bytes(ca_framer *f, const uint8_t *bytes, size_t n, ca_frame_event *ev);
/* Pushes one received byte: ca_framer_push_bytes of one byte. */
ca_frame_event ca_framer_push(ca_framer *f, uint8_t byte);

#ifdef __cplusplus
}
#endif

#endif /* COOPARM_PROTOCOL_H */
