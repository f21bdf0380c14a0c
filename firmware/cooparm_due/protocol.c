/*
 * cooparm Due link protocol 1.0: implementation. See protocol.h and
 * docs/protocol.md. Plain C99; no allocation; every access is bounds
 * checked against the lengths passed in.
 */
#include "protocol.h"

#include <string.h>

CA_OPTIMIZE_FOR_SPEED

/* CRC-32C by slicing-by-4 (four 256-entry tables, 4 KB) for the reflected
 * polynomial 0x82F63B78. Entry i of table 0 is the CRC register after
 * shifting byte i through eight rounds; entry i of table k is entry i of
 * table k - 1 shifted through one more byte of zeros. With them the loop
 * takes four bytes a turn: the register XOR the next four bytes (as a
 * little-endian word) gives four independent lookups, one per byte, the
 * first byte in table 3, the last in table 0. The bytes before the first
 * 4-byte boundary and those after the last go one at a time through
 * table 0, so that every word load is aligned.
 *
 * The tables are computed on the first call, into RAM: on the Due,
 * constant data stays in flash, where each read of a table (four per four
 * message bytes, at indices no buffer can predict) waits for the flash; in
 * SRAM (4 KB of the 96 KB) they are read without wait states. The result is
 * checked against the CRC-32C check value, the RFC 3720 vectors and the
 * bitwise definition by firmware/test/test_protocol.c, at every alignment
 * and length. */
#define CRC32C_POLY 0x82F63B78u
static uint32_t crc32c_table[4][256];
static bool crc32c_table_ready;

static void crc32c_fill_table(void)
{
    uint32_t i, k;
    for (i = 0; i < 256u; i++) {
        uint32_t c = i;
        for (k = 0; k < 8u; k++) {
            c = (c & 1u) ? (c >> 1) ^ CRC32C_POLY : c >> 1;
        }
        crc32c_table[0][i] = c;
    }
    for (k = 1; k < 4u; k++) {
        for (i = 0; i < 256u; i++) {
            uint32_t c = crc32c_table[k - 1u][i];
            crc32c_table[k][i] = crc32c_table[0][c & 0xFFu] ^ (c >> 8);
        }
    }
    crc32c_table_ready = true;
}

/* The four bytes at p, which is 4-byte aligned, as a little-endian word:
 * GCC turns this into one word load on a little-endian target. */
static uint32_t load_le32_aligned(const uint8_t *p)
{
#if defined(__GNUC__)
    p = (const uint8_t *)__builtin_assume_aligned(p, 4);
#endif
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

CA_RAMFUNC uint32_t ca_crc32c(const uint8_t *data, size_t len)
{
    const uint32_t *const t0 = crc32c_table[0], *const t1 = crc32c_table[1];
    const uint32_t *const t2 = crc32c_table[2], *const t3 = crc32c_table[3];
    uint32_t c = 0xFFFFFFFFu;
    const uint8_t *end = data + len;
    if (!crc32c_table_ready) {
        crc32c_fill_table();
    }
    /* up to the first 4-byte boundary, one byte at a time */
    while (data != end && ((uintptr_t)data & 3u) != 0) {
        c = t0[(c ^ *data++) & 0xFFu] ^ (c >> 8);
    }
    /* four bytes per turn of the loop */
    {
        const uint8_t *const words_end = data + ((size_t)(end - data) & ~(size_t)3u);
        while (data != words_end) {
            uint32_t x = c ^ load_le32_aligned(data);
            c = t3[x & 0xFFu] ^ t2[(x >> 8) & 0xFFu] ^ t1[(x >> 16) & 0xFFu] ^ t0[x >> 24];
            data += 4;
        }
    }
    /* the rest */
    while (data != end) {
        c = t0[(c ^ *data++) & 0xFFu] ^ (c >> 8);
    }
    return c ^ 0xFFFFFFFFu;
}

/* ---- COBS ------------------------------------------------------------ */

/* Where the block that starts at code_p must stop taking bytes: after its
 * code byte and 254 data bytes, or at the end of dst, whichever is first. */
static uint8_t *cobs_block_limit(uint8_t *code_p, uint8_t *d_end)
{
    return (size_t)(d_end - code_p) > 0xFFu ? code_p + 0xFF : d_end;
}

/* COBS-encodes in place the n bytes at buf + 1, n <= 254: such input has
 * no full block, so its encoding is a code byte, buf[0], then the bytes
 * themselves with each zero replaced by its block's code, the distance to
 * the next zero (or to the end). The loop runs from the end, so that each
 * zero it meets takes the distance to the zero found before it; it only
 * reads the nonzero bytes. */
CA_RAMFUNC static void cobs_stuff(uint8_t *buf, size_t n)
{
    uint8_t *const first = buf + 1;
    uint8_t *p = first + n, *next = p;
    while (p != first) {
        if (*--p == 0) {
            *p = (uint8_t)(next - p);
            next = p;
        }
    }
    *buf = (uint8_t)(next - buf);
}

/* Each block is a code byte and a run of up to 254 nonzero bytes; the code
 * is the run's length + 1, and a code below 0xFF stands for a zero after
 * the run. Returns 0 when the encoding does not fit in cap bytes. Input of
 * up to 254 bytes (every message) is copied one byte on and stuffed in
 * place (cobs_stuff); longer input takes the general loop, which also
 * closes a block at 254 bytes and stops at the end of dst. */
size_t ca_cobs_encode(const uint8_t *src, size_t len, uint8_t *dst, size_t cap)
{
    const uint8_t *s = src;
    const uint8_t *const s_end = src + len;
    uint8_t *const d_end = dst + cap;
    uint8_t *code_p = dst, *d = dst + 1, *lim;
    if (len <= 0xFEu && cap > len) {
        memcpy(dst + 1, src, len);
        cobs_stuff(dst, len);
        return len + 1u;
    }
    if (cap < 1) {
        return 0;
    }
    lim = cobs_block_limit(code_p, d_end);
    for (; s != s_end; s++) {
        uint8_t b = *s;
        if (b != 0 && d != lim) {
            *d++ = b;
            continue;
        }
        if (d - code_p == 0xFF) {
            /* 254 bytes in the block and input left: close it (no zero) */
            *code_p = 0xFF;
            if (d == d_end) {
                return 0;
            }
            code_p = d++;
            lim = cobs_block_limit(code_p, d_end);
        }
        if (b != 0) {
            if (d == lim) {
                return 0; /* dst is full */
            }
            *d++ = b;
            continue;
        }
        /* a zero: close the block, open the next */
        *code_p = (uint8_t)(d - code_p);
        if (d == d_end) {
            return 0;
        }
        code_p = d++;
        lim = cobs_block_limit(code_p, d_end);
    }
    *code_p = (uint8_t)(d - code_p);
    return (size_t)(d - dst);
}

ca_err ca_cobs_decode(const uint8_t *src, size_t len, uint8_t *dst, size_t cap,
                      size_t *out_len)
{
    size_t r = 0, w = 0;
    if (len == 0) {
        return CA_ERR_COBS;
    }
    while (r < len) {
        uint8_t code = src[r];
        size_t run;
        if (code == 0) {
            return CA_ERR_COBS;
        }
        run = (size_t)code - 1u;
        if (run > len - r - 1u) {
            return CA_ERR_COBS; /* truncated */
        }
        if (run > cap - w) {
            return CA_ERR_BUFFER;
        }
        {
            const uint8_t *p = src + r + 1u, *run_end = p + run;
            uint8_t *d = dst + w;
            while (p != run_end) {
                uint8_t b = *p++;
                if (b == 0) {
                    return CA_ERR_COBS;
                }
                *d++ = b;
            }
            w += run;
        }
        r += 1u + run;
        if (code != 0xFF && r < len) {
            if (w >= cap) {
                return CA_ERR_BUFFER;
            }
            dst[w++] = 0;
        }
    }
    *out_len = w;
    return CA_OK;
}

/* ---- little-endian helpers ------------------------------------------- */

static void put_u16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)(v >> 8);
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFu);
    p[1] = (uint8_t)((v >> 8) & 0xFFu);
    p[2] = (uint8_t)((v >> 16) & 0xFFu);
    p[3] = (uint8_t)(v >> 24);
}

static uint16_t get_u16(const uint8_t *p)
{
    return (uint16_t)((uint16_t)p[0] | ((uint16_t)p[1] << 8));
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

/* Two's complement conversion without implementation-defined casts. */
static uint16_t i16_bits(int16_t v)
{
    return v < 0 ? (uint16_t)(65536L + (long)v) : (uint16_t)v;
}

static int16_t bits_i16(uint16_t u)
{
    return u >= 0x8000u ? (int16_t)((long)u - 65536L) : (int16_t)u;
}

/* ---- messages ------------------------------------------------------- */

size_t ca_message_len(uint8_t type)
{
    size_t payload;
    switch (type) {
    case CA_MSG_HELLO:
        payload = 4;
        break;
    case CA_MSG_HELLO_ACK:
        payload = 15;
        break;
    case CA_MSG_ARM:
    case CA_MSG_DISARM:
        payload = 0;
        break;
    case CA_MSG_COMMAND:
        payload = 2u * CA_JOINTS;
        break;
    case CA_MSG_TELEMETRY:
        payload = 2u + 2u + 1u + 2u * CA_JOINTS + 2u * CA_JOINTS + 4u * 5u;
        break;
    case CA_MSG_FAULT:
        payload = 5;
        break;
    case CA_MSG_PING:
    case CA_MSG_PONG:
        payload = 4;
        break;
    default:
        return 0;
    }
    return CA_HEADER_LEN + payload + CA_CRC_LEN;
}

size_t ca_encode(const ca_msg *m, uint8_t *buf, size_t cap)
{
    size_t n = ca_message_len(m->type);
    uint8_t *p;
    int j;
    if (n == 0 || cap < n) {
        return 0;
    }
    buf[0] = m->version;
    buf[1] = m->type;
    put_u16(buf + 2, m->seq);
    put_u32(buf + 4, m->timestamp_us);
    p = buf + CA_HEADER_LEN;
    switch (m->type) {
    case CA_MSG_HELLO:
        put_u32(p, m->body.hello.host_id);
        break;
    case CA_MSG_HELLO_ACK: {
        const ca_hello_ack *a = &m->body.hello_ack;
        p[0] = a->result;
        p[1] = a->fw_major;
        p[2] = a->fw_minor;
        p[3] = a->fw_patch;
        p[4] = a->joint_count;
        p[5] = a->adc_bits;
        p[6] = a->pwm_bits;
        put_u16(p + 7, a->watchdog_ms);
        put_u16(p + 9, a->max_command_rate_hz);
        put_u32(p + 11, a->host_id);
        break;
    }
    case CA_MSG_COMMAND:
        for (j = 0; j < CA_JOINTS; j++) {
            put_u16(p + 2 * j, i16_bits(m->body.command.duty[j]));
        }
        break;
    case CA_MSG_TELEMETRY: {
        const ca_telemetry *t = &m->body.telemetry;
        put_u16(p, t->ack_seq);
        put_u16(p + 2, t->status);
        p[4] = t->fault_code;
        for (j = 0; j < CA_JOINTS; j++) {
            put_u16(p + 5 + 2 * j, t->adc[j]);
            put_u16(p + 17 + 2 * j, i16_bits(t->applied[j]));
        }
        put_u32(p + 29, t->counters.crc_errors);
        put_u32(p + 33, t->counters.framing_errors);
        put_u32(p + 37, t->counters.length_errors);
        put_u32(p + 41, t->counters.seq_gaps);
        put_u32(p + 45, t->counters.other_errors);
        break;
    }
    case CA_MSG_FAULT:
        p[0] = m->body.fault.code;
        put_u32(p + 1, m->body.fault.detail);
        break;
    case CA_MSG_PING:
    case CA_MSG_PONG:
        put_u32(p, m->body.ping.nonce);
        break;
    default: /* Arm, Disarm: no payload */
        break;
    }
    put_u32(buf + n - CA_CRC_LEN, ca_crc32c(buf, n - CA_CRC_LEN));
    return n;
}

/* The message is encoded at buf + 1 and COBS-encoded where it lies: a
 * message (at most CA_MAX_MESSAGE_LEN bytes, at most 254) becomes its code
 * byte and its own bytes, zeros replaced, then the delimiter. */
typedef char ca_message_fits_in_one_cobs_block[CA_MAX_MESSAGE_LEN <= 254u ? 1 : -1];
size_t ca_encode_frame(const ca_msg *m, uint8_t *buf, size_t cap)
{
    size_t n;
    if (cap < 2) {
        return 0;
    }
    n = ca_encode(m, buf + 1, cap - 2u);
    if (n == 0) {
        return 0;
    }
    cobs_stuff(buf, n);
    buf[n + 1u] = 0;
    return n + 2u;
}

/* Every check comes before the first write to *out; the fields are then
 * read from buf straight into it. */
ca_err ca_decode(const uint8_t *buf, size_t len, ca_msg *out)
{
    const uint8_t *p = buf + CA_HEADER_LEN;
    uint8_t version, type;
    size_t want;
    int j;
    if (len < CA_MIN_MESSAGE_LEN) {
        return CA_ERR_TOO_SHORT;
    }
    if (ca_crc32c(buf, len - CA_CRC_LEN) != get_u32(buf + len - CA_CRC_LEN)) {
        return CA_ERR_BAD_CRC;
    }
    version = buf[0];
    type = buf[1];
    want = ca_message_len(type);
    if (type != CA_MSG_HELLO && type != CA_MSG_HELLO_ACK &&
        CA_VERSION_MAJOR(version) != CA_PROTO_MAJOR) {
        return CA_ERR_VERSION;
    }
    if (want == 0) {
        return CA_ERR_UNKNOWN_TYPE;
    }
    if (len != want) {
        return CA_ERR_BAD_LENGTH;
    }
    out->version = version;
    out->type = type;
    out->seq = get_u16(buf + 2);
    out->timestamp_us = get_u32(buf + 4);
    switch (type) {
    case CA_MSG_HELLO:
        out->body.hello.host_id = get_u32(p);
        break;
    case CA_MSG_HELLO_ACK: {
        ca_hello_ack *a = &out->body.hello_ack;
        a->result = p[0];
        a->fw_major = p[1];
        a->fw_minor = p[2];
        a->fw_patch = p[3];
        a->joint_count = p[4];
        a->adc_bits = p[5];
        a->pwm_bits = p[6];
        a->watchdog_ms = get_u16(p + 7);
        a->max_command_rate_hz = get_u16(p + 9);
        a->host_id = get_u32(p + 11);
        break;
    }
    case CA_MSG_COMMAND:
        for (j = 0; j < CA_JOINTS; j++) {
            out->body.command.duty[j] = bits_i16(get_u16(p + 2 * j));
        }
        break;
    case CA_MSG_TELEMETRY: {
        ca_telemetry *t = &out->body.telemetry;
        t->ack_seq = get_u16(p);
        t->status = get_u16(p + 2);
        t->fault_code = p[4];
        for (j = 0; j < CA_JOINTS; j++) {
            t->adc[j] = get_u16(p + 5 + 2 * j);
            t->applied[j] = bits_i16(get_u16(p + 17 + 2 * j));
        }
        t->counters.crc_errors = get_u32(p + 29);
        t->counters.framing_errors = get_u32(p + 33);
        t->counters.length_errors = get_u32(p + 37);
        t->counters.seq_gaps = get_u32(p + 41);
        t->counters.other_errors = get_u32(p + 45);
        break;
    }
    case CA_MSG_FAULT:
        out->body.fault.code = p[0];
        out->body.fault.detail = get_u32(p + 1);
        break;
    case CA_MSG_PING:
    case CA_MSG_PONG:
        out->body.ping.nonce = get_u32(p);
        break;
    default: /* Arm, Disarm: no payload */
        break;
    }
    return CA_OK;
}

ca_err ca_decode_frame(const uint8_t *frame, size_t len, ca_msg *out)
{
    uint8_t raw[CA_MAX_MESSAGE_LEN];
    size_t n = 0;
    ca_err e;
    if (len > 0 && frame[len - 1u] == 0) {
        len--;
    }
    if (len > CA_MAX_FRAME_LEN) {
        return CA_ERR_OVERSIZE;
    }
    e = ca_cobs_decode(frame, len, raw, sizeof raw, &n);
    if (e != CA_OK) {
        return e;
    }
    return ca_decode(raw, n, out);
}

/* ---- framer ---------------------------------------------------------- */

void ca_framer_init(ca_framer *f)
{
    memset(f, 0, sizeof *f);
}

/* The end of a frame (its 0x00 delimiter), with raw wire bytes, a block
 * still owed run data bytes and out_len bytes decoded. */
static ca_frame_event framer_end(ca_framer *f, size_t raw, size_t run, size_t out_len)
{
    if (f->overflow) {
        f->overflow = false;
        f->oversize++;
        f->out_len = 0;
        return CA_FRAME_ERR_OVERSIZE;
    }
    if (raw == 0) {
        return CA_FRAME_NONE;
    }
    if (run != 0) {
        f->cobs_errors++; /* a block runs past the end of the frame */
        f->out_len = 0;
        return CA_FRAME_ERR_COBS;
    }
    f->out_len = out_len;
    f->frames++;
    return CA_FRAME_READY;
}

/* COBS decoding as the bytes arrive: a code byte b opens a block of b - 1
 * data bytes, which are copied to out. Every block before the last stands
 * for a zero after its data, so each code byte but the frame's first puts
 * a zero first. (A block of code 0xFF stands for none, but its 254 data
 * bytes make a frame longer than CA_MAX_FRAME_LEN: it ends as an oversize
 * frame or, cut short, as a COBS error, and its zero is never seen.) A
 * frame of at most CA_MAX_FRAME_LEN wire bytes decodes to at most one byte
 * fewer, so out (CA_MAX_MESSAGE_LEN) holds it. */
typedef char ca_frame_shorter_than_a_full_cobs_block[CA_MAX_FRAME_LEN < 255u ? 1 : -1];
CA_RAMFUNC size_t ca_framer_push_bytes(ca_framer *f, const uint8_t *bytes, size_t n,
                                       ca_frame_event *ev)
{
    const uint8_t *p = bytes, *const end = bytes + n;
    size_t raw = f->raw_len, run = f->run;
    uint8_t *w = f->out + (raw != 0 ? f->out_len : 0u);
    *ev = CA_FRAME_NONE;
    while (p != end) {
        uint8_t b = *p++;
        if (b == 0) {
            *ev = framer_end(f, raw, run, (size_t)(w - f->out));
            raw = 0;
            run = 0;
            w = f->out;
            if (*ev != CA_FRAME_NONE) {
                break;
            }
        } else if (raw == CA_MAX_FRAME_LEN) {
            f->overflow = true; /* dropped up to the delimiter */
        } else {
            raw++;
            if (run != 0) {
                *w++ = b;
                run--;
            } else { /* a code byte */
                if (raw != 1u) {
                    *w++ = 0; /* the zero the block before stood for */
                }
                run = (size_t)b - 1u;
            }
        }
    }
    f->raw_len = raw;
    f->run = run;
    if (raw != 0) {
        f->out_len = (size_t)(w - f->out);
    }
    return (size_t)(p - bytes);
}

ca_frame_event ca_framer_push(ca_framer *f, uint8_t byte)
{
    ca_frame_event ev;
    (void)ca_framer_push_bytes(f, &byte, 1, &ev);
    return ev;
}
