/*
 * Host tests of the firmware's protocol codec and device state machine.
 * Built and run by `make -C firmware test`. Reads the shared vectors
 * (firmware/test_vectors/vectors.txt, path in argv[1]) and runs the same
 * state-machine scenarios as crates/due-link/tests/device.rs.
 */
#include "../cooparm_due/device.h"
#include "../cooparm_due/protocol.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int passed, failed;

#define CHECK(cond)                                                          \
    do {                                                                     \
        if (cond) {                                                          \
            passed++;                                                        \
        } else {                                                             \
            failed++;                                                        \
            fprintf(stderr, "FAIL %s:%d: %s\n", __FILE__, __LINE__, #cond);  \
        }                                                                    \
    } while (0)

#define CHECKF(cond, ...)                                                    \
    do {                                                                     \
        if (cond) {                                                          \
            passed++;                                                        \
        } else {                                                             \
            failed++;                                                        \
            fprintf(stderr, "FAIL %s:%d: %s: ", __FILE__, __LINE__, #cond);  \
            fprintf(stderr, __VA_ARGS__);                                    \
            fputc('\n', stderr);                                             \
        }                                                                    \
    } while (0)

static const uint16_t ADC[CA_JOINTS] = {100, 200, 300, 400, 500, 4095};

/* ---- helpers ------------------------------------------------------- */

static int hexval(char c)
{
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
}

/* Parses hex into out; returns byte count or -1. */
static int unhex(const char *s, uint8_t *out, size_t cap)
{
    size_t n = strlen(s), i;
    if (n % 2 != 0 || n / 2 > cap) return -1;
    for (i = 0; i < n / 2; i++) {
        int hi = hexval(s[2 * i]), lo = hexval(s[2 * i + 1]);
        if (hi < 0 || lo < 0) return -1;
        out[i] = (uint8_t)(hi * 16 + lo);
    }
    return (int)(n / 2);
}

static const char *err_name(ca_err e)
{
    switch (e) {
    case CA_OK: return "ok";
    case CA_ERR_TOO_SHORT: return "TooShort";
    case CA_ERR_BAD_CRC: return "BadCrc";
    case CA_ERR_VERSION: return "VersionMismatch";
    case CA_ERR_UNKNOWN_TYPE: return "UnknownType";
    case CA_ERR_BAD_LENGTH: return "BadLength";
    case CA_ERR_COBS: return "Cobs";
    case CA_ERR_OVERSIZE: return "Oversize";
    case CA_ERR_BUFFER: return "Buffer";
    }
    return "?";
}

static ca_msg mk(uint8_t type, uint16_t seq, uint32_t ts)
{
    ca_msg m;
    memset(&m, 0, sizeof m);
    m.version = CA_PROTO_VERSION;
    m.type = type;
    m.seq = seq;
    m.timestamp_us = ts;
    return m;
}

/* ---- vectors ------------------------------------------------------- */

#define MAX_VECTORS 128
struct vector {
    char name[64];
    char expect[32];
    uint8_t msg[256];
    int msg_len; /* -1 for '-' */
    uint8_t frame[256];
    int frame_len;
};
static struct vector vectors[MAX_VECTORS];
static int n_vectors;

static const struct vector *find_vector(const char *name)
{
    int i;
    for (i = 0; i < n_vectors; i++) {
        if (strcmp(vectors[i].name, name) == 0) return &vectors[i];
    }
    return NULL;
}

static int load_vectors(const char *path)
{
    static char line[2048];
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        fprintf(stderr, "cannot open %s\n", path);
        return -1;
    }
    while (fgets(line, sizeof line, f) != NULL) {
        char *name, *expect, *msg, *frame, *nl;
        struct vector *v;
        nl = strpbrk(line, "\r\n");
        if (nl != NULL) *nl = '\0';
        if (line[0] == '#' || line[0] == '\0') continue;
        if (n_vectors >= MAX_VECTORS) break;
        v = &vectors[n_vectors];
        name = strtok(line, "\t");
        expect = strtok(NULL, "\t");
        msg = strtok(NULL, "\t");
        frame = strtok(NULL, "\t");
        if (name == NULL || expect == NULL || msg == NULL || frame == NULL ||
            strtok(NULL, "\t") != NULL) {
            fprintf(stderr, "malformed vector line %d\n", n_vectors + 1);
            fclose(f);
            return -1;
        }
        snprintf(v->name, sizeof v->name, "%s", name);
        snprintf(v->expect, sizeof v->expect, "%s", expect);
        v->msg_len = strcmp(msg, "-") == 0 ? -1 : unhex(msg, v->msg, sizeof v->msg);
        v->frame_len = unhex(frame, v->frame, sizeof v->frame);
        if (v->frame_len < 1 || (strcmp(msg, "-") != 0 && v->msg_len < 0)) {
            fprintf(stderr, "bad hex in vector %s\n", v->name);
            fclose(f);
            return -1;
        }
        n_vectors++;
    }
    fclose(f);
    return 0;
}

static void test_vectors_both_ways(void)
{
    int i, n_ok = 0, n_bad = 0;
    int types_seen[16] = {0};
    for (i = 0; i < n_vectors; i++) {
        const struct vector *v = &vectors[i];
        uint8_t buf[256];
        ca_msg m;
        ca_err e;
        size_t n;
        if (strcmp(v->expect, "ok") == 0) {
            /* bytes -> message -> bytes */
            e = ca_decode(v->msg, (size_t)v->msg_len, &m);
            CHECKF(e == CA_OK, "%s: decode gave %s", v->name, err_name(e));
            if (e != CA_OK) continue;
            if (m.type < 16) types_seen[m.type] = 1;
            n = ca_encode(&m, buf, sizeof buf);
            CHECKF(n == (size_t)v->msg_len && memcmp(buf, v->msg, n) == 0,
                   "%s: re-encode differs", v->name);
            /* message -> frame */
            n = ca_encode_frame(&m, buf, sizeof buf);
            CHECKF(n == (size_t)v->frame_len && memcmp(buf, v->frame, n) == 0,
                   "%s: frame differs", v->name);
            /* frame -> message */
            {
                ca_msg m2;
                uint8_t b2[256];
                size_t n2;
                e = ca_decode_frame(v->frame, (size_t)v->frame_len, &m2);
                CHECKF(e == CA_OK, "%s: decode_frame gave %s", v->name, err_name(e));
                n2 = ca_encode(&m2, b2, sizeof b2);
                CHECKF(n2 == (size_t)v->msg_len && memcmp(b2, v->msg, n2) == 0,
                       "%s: decode_frame content differs", v->name);
            }
            /* frame through the framer -> message bytes */
            {
                ca_framer f;
                int k, ready = 0;
                ca_framer_init(&f);
                for (k = 0; k < v->frame_len; k++) {
                    ca_frame_event ev = ca_framer_push(&f, v->frame[k]);
                    if (ev == CA_FRAME_READY) {
                        ready++;
                        CHECKF(f.out_len == (size_t)v->msg_len &&
                                   memcmp(f.out, v->msg, f.out_len) == 0,
                               "%s: framer output differs", v->name);
                    }
                }
                CHECKF(ready == 1, "%s: framer gave %d frames", v->name, ready);
            }
            n_ok++;
        } else {
            e = ca_decode_frame(v->frame, (size_t)v->frame_len, &m);
            CHECKF(strcmp(err_name(e), v->expect) == 0, "%s: expected %s, got %s",
                   v->name, v->expect, err_name(e));
            if (v->msg_len >= 0) {
                uint8_t raw[256];
                size_t rn = 0;
                CHECK(ca_cobs_decode(v->frame, (size_t)v->frame_len - 1u, raw, sizeof raw,
                                     &rn) == CA_OK);
                CHECKF(rn == (size_t)v->msg_len && memcmp(raw, v->msg, rn) == 0,
                       "%s: COBS content differs", v->name);
                e = ca_decode(v->msg, (size_t)v->msg_len, &m);
                CHECKF(strcmp(err_name(e), v->expect) == 0, "%s: expected %s, got %s",
                       v->name, v->expect, err_name(e));
            }
            n_bad++;
        }
    }
    CHECKF(n_ok >= 20 && n_bad >= 10, "only %d valid and %d invalid vectors", n_ok, n_bad);
    for (i = CA_MSG_HELLO; i <= CA_MSG_PONG; i++) {
        CHECKF(types_seen[i], "no valid vector of type %d", i);
    }
}

/* Messages built field by field here must encode to the vectors' bytes:
 * checks encode independently of decode. */
static void check_encodes_to(const ca_msg *m, const char *name)
{
    const struct vector *v = find_vector(name);
    uint8_t buf[256];
    size_t n;
    CHECKF(v != NULL, "vector %s missing", name);
    if (v == NULL) return;
    n = ca_encode(m, buf, sizeof buf);
    CHECKF(n == (size_t)v->msg_len && memcmp(buf, v->msg, n) == 0, "%s: hand-built differs",
           name);
}

static void test_hand_built_vectors(void)
{
    ca_msg m;
    int j;
    static const int16_t duty[6] = {0, 1, -1, 32767, -32767, -32768};
    static const uint16_t adc[6] = {0, 1, 2048, 4095, 1234, 3000};
    static const int16_t applied[6] = {0, -1, 1, 32767, -32767, 1000};

    m = mk(CA_MSG_HELLO, 0, 0);
    m.body.hello.host_id = 0x12345678u;
    check_encodes_to(&m, "hello");

    m = mk(CA_MSG_HELLO_ACK, 0, 250);
    m.body.hello_ack.result = CA_HELLO_ACCEPTED;
    m.body.hello_ack.fw_major = 0;
    m.body.hello_ack.fw_minor = 1;
    m.body.hello_ack.fw_patch = 0;
    m.body.hello_ack.joint_count = 6;
    m.body.hello_ack.adc_bits = 12;
    m.body.hello_ack.pwm_bits = 12;
    m.body.hello_ack.watchdog_ms = 50;
    m.body.hello_ack.max_command_rate_hz = 1000;
    m.body.hello_ack.host_id = 0x12345678u;
    check_encodes_to(&m, "hello_ack");

    m = mk(CA_MSG_ARM, 1, 1000);
    check_encodes_to(&m, "arm");
    m = mk(CA_MSG_DISARM, 9, 123456789u);
    check_encodes_to(&m, "disarm");

    m = mk(CA_MSG_COMMAND, 2, 5000);
    for (j = 0; j < 6; j++) m.body.command.duty[j] = duty[j];
    check_encodes_to(&m, "command_mixed");

    m = mk(CA_MSG_TELEMETRY, 17, 2000000u);
    m.body.telemetry.ack_seq = 42;
    m.body.telemetry.status = CA_STATUS_ARMED | CA_STATUS_HANDSHAKEN;
    m.body.telemetry.fault_code = CA_FAULT_NONE;
    for (j = 0; j < 6; j++) {
        m.body.telemetry.adc[j] = adc[j];
        m.body.telemetry.applied[j] = applied[j];
    }
    m.body.telemetry.counters.crc_errors = 1;
    m.body.telemetry.counters.framing_errors = 2;
    m.body.telemetry.counters.length_errors = 3;
    m.body.telemetry.counters.seq_gaps = 4;
    m.body.telemetry.counters.other_errors = 5;
    check_encodes_to(&m, "telemetry");

    m = mk(CA_MSG_FAULT, 5, 60000);
    m.body.fault.code = CA_FAULT_LINK_WATCHDOG;
    m.body.fault.detail = 50000;
    check_encodes_to(&m, "fault_watchdog");

    m = mk(CA_MSG_PING, 7, 777);
    m.body.ping.nonce = 0xDEADBEEFu;
    check_encodes_to(&m, "ping");
    m = mk(CA_MSG_PONG, 8, 888);
    m.body.ping.nonce = 0xDEADBEEFu;
    check_encodes_to(&m, "pong");
}

/* ---- CRC and COBS against published values ----------------------- */

static void test_crc(void)
{
    uint8_t buf[32];
    int i, k;
    CHECK(ca_crc32c((const uint8_t *)"123456789", 9) == 0xE3069283u);
    CHECK(CA_CRC32C_CHECK == 0xE3069283u);
    CHECK(ca_crc32c(buf, 0) == 0);
    /* RFC 3720, appendix B.4 */
    memset(buf, 0, sizeof buf);
    CHECK(ca_crc32c(buf, 32) == 0x8A9136AAu);
    memset(buf, 0xFF, sizeof buf);
    CHECK(ca_crc32c(buf, 32) == 0x62A8AB43u);
    for (i = 0; i < 32; i++) buf[i] = (uint8_t)i;
    CHECK(ca_crc32c(buf, 32) == 0x46DD794Eu);
    for (i = 0; i < 32; i++) buf[i] = (uint8_t)(31 - i);
    CHECK(ca_crc32c(buf, 32) == 0x113FDB5Cu);
    /* table against the bitwise definition, for every single byte */
    for (i = 0; i < 256; i++) {
        uint32_t c = 0xFFFFFFFFu ^ (uint32_t)i;
        uint8_t b = (uint8_t)i;
        for (k = 0; k < 8; k++) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
        if (ca_crc32c(&b, 1) != (c ^ 0xFFFFFFFFu)) {
            CHECKF(0, "table entry %d", i);
            return;
        }
    }
    passed++;
    /* against the bitwise definition at every start alignment and every
     * length up to past the longest message: the word loop, its head and
     * its tail */
    {
        uint8_t data[8 + CA_MAX_MESSAGE_LEN + 16];
        size_t off, len, j;
        int bad = 0;
        uint32_t x = 0x2545F491u;
        for (j = 0; j < sizeof data; j++) {
            x = x * 1103515245u + 12345u;
            data[j] = (uint8_t)(x >> 24);
        }
        for (off = 0; off < 8; off++) {
            for (len = 0; off + len <= sizeof data; len++) {
                uint32_t c = 0xFFFFFFFFu;
                for (j = 0; j < len; j++) {
                    c ^= data[off + j];
                    for (k = 0; k < 8; k++) c = (c & 1u) ? (c >> 1) ^ 0x82F63B78u : c >> 1;
                }
                if (ca_crc32c(data + off, len) != (c ^ 0xFFFFFFFFu)) bad++;
            }
        }
        CHECKF(bad == 0, "%d of the CRCs at offsets 0..7 differ from the bitwise definition", bad);
    }
}

static void check_cobs(const uint8_t *raw, size_t rn, const uint8_t *enc, size_t en)
{
    uint8_t buf[600];
    size_t n = ca_cobs_encode(raw, rn, buf, sizeof buf), dn = 0;
    CHECKF(n == en && memcmp(buf, enc, en) == 0, "COBS encode of %u bytes", (unsigned)rn);
    CHECK(ca_cobs_decode(enc, en, buf, sizeof buf, &dn) == CA_OK && dn == rn &&
          memcmp(buf, raw, rn) == 0);
}

/* Wikipedia "Consistent Overhead Byte Stuffing" examples. */
static void test_cobs(void)
{
    static const uint8_t r1[] = {0x00}, e1[] = {0x01, 0x01};
    static const uint8_t r2[] = {0x00, 0x00}, e2[] = {0x01, 0x01, 0x01};
    static const uint8_t r3[] = {0x00, 0x11, 0x00}, e3[] = {0x01, 0x02, 0x11, 0x01};
    static const uint8_t r4[] = {0x11, 0x22, 0x00, 0x33}, e4[] = {0x03, 0x11, 0x22, 0x02, 0x33};
    static const uint8_t r5[] = {0x11, 0x22, 0x33, 0x44}, e5[] = {0x05, 0x11, 0x22, 0x33, 0x44};
    static const uint8_t r6[] = {0x11, 0x00, 0x00, 0x00}, e6[] = {0x02, 0x11, 0x01, 0x01, 0x01};
    uint8_t raw[300], enc[300], out[300];
    size_t i, n = 0;
    check_cobs(r1, 1, e1, 2);
    check_cobs(r2, 2, e2, 3);
    check_cobs(r3, 3, e3, 4);
    check_cobs(r4, 4, e4, 5);
    check_cobs(r5, 4, e5, 5);
    check_cobs(r6, 4, e6, 5);
    /* 7: 01..FE -> FF 01..FE */
    for (i = 0; i < 254; i++) raw[i] = (uint8_t)(i + 1);
    enc[0] = 0xFF;
    memcpy(enc + 1, raw, 254);
    check_cobs(raw, 254, enc, 255);
    /* 9: 01..FF -> FF 01..FE 02 FF */
    raw[254] = 0xFF;
    enc[255] = 0x02;
    enc[256] = 0xFF;
    check_cobs(raw, 255, enc, 257);
    /* 8: 00 01..FE -> 01 FF 01..FE */
    raw[0] = 0;
    for (i = 1; i < 255; i++) raw[i] = (uint8_t)i;
    enc[0] = 0x01;
    enc[1] = 0xFF;
    for (i = 0; i < 254; i++) enc[2 + i] = (uint8_t)(i + 1);
    check_cobs(raw, 255, enc, 256);
    /* empty message */
    CHECK(ca_cobs_encode(raw, 0, enc, sizeof enc) == 1 && enc[0] == 0x01);
    /* malformed and undersized */
    {
        static const uint8_t t1[] = {0x03, 0x11}, t2[] = {0x03, 0x11, 0x00};
        CHECK(ca_cobs_decode(t1, 0, out, sizeof out, &n) == CA_ERR_COBS);
        CHECK(ca_cobs_decode(t1, 2, out, sizeof out, &n) == CA_ERR_COBS);
        CHECK(ca_cobs_decode(t2, 3, out, sizeof out, &n) == CA_ERR_COBS);
        CHECK(ca_cobs_encode(r5, 4, enc, 4) == 0);
        CHECK(ca_cobs_decode(e5, 5, out, 3, &n) == CA_ERR_BUFFER);
    }
}

/* ---- framer ---------------------------------------------------------- */

static int count_decoded(const uint8_t *stream, size_t len, ca_msg *out, int cap)
{
    ca_framer f;
    size_t i;
    int n = 0;
    ca_framer_init(&f);
    for (i = 0; i < len; i++) {
        if (ca_framer_push(&f, stream[i]) == CA_FRAME_READY) {
            ca_msg m;
            if (ca_decode(f.out, f.out_len, &m) == CA_OK && n < cap) out[n++] = m;
        }
    }
    return n;
}

static void test_resync_after_garbage(void)
{
    uint8_t stream[1024];
    size_t len = 0, n, i;
    ca_msg got[8];
    ca_msg a = mk(CA_MSG_PING, 1, 10), b = mk(CA_MSG_PING, 2, 20), c = mk(CA_MSG_ARM, 3, 30);
    int k;
    a.body.ping.nonce = 111;
    b.body.ping.nonce = 222;
    /* garbage without a zero, then three frames: only the first is lost */
    for (i = 0; i < 37; i++) stream[len++] = (uint8_t)(0x5A + i);
    len += ca_encode_frame(&a, stream + len, sizeof stream - len);
    len += ca_encode_frame(&b, stream + len, sizeof stream - len);
    len += ca_encode_frame(&c, stream + len, sizeof stream - len);
    k = count_decoded(stream, len, got, 8);
    CHECK(k == 2);
    CHECK(k == 2 && got[0].type == CA_MSG_PING && got[0].body.ping.nonce == 222);
    CHECK(k == 2 && got[1].type == CA_MSG_ARM && got[1].seq == 3);
    /* a leading 0x00 after the garbage saves the first frame too */
    len = 0;
    for (i = 0; i < 10; i++) stream[len++] = 0xEE;
    stream[len++] = 0x00;
    len += ca_encode_frame(&a, stream + len, sizeof stream - len);
    CHECK(count_decoded(stream, len, got, 8) == 1 && got[0].body.ping.nonce == 111);
    /* oversize garbage (longer than the buffer) then a frame */
    len = 0;
    for (i = 0; i < 300; i++) stream[len++] = 0x77;
    stream[len++] = 0x00;
    len += ca_encode_frame(&b, stream + len, sizeof stream - len);
    {
        ca_framer f;
        int over = 0, ready = 0;
        ca_framer_init(&f);
        for (i = 0; i < len; i++) {
            ca_frame_event ev = ca_framer_push(&f, stream[i]);
            if (ev == CA_FRAME_ERR_OVERSIZE) over++;
            if (ev == CA_FRAME_READY) ready++;
        }
        CHECK(over == 1 && ready == 1 && f.oversize == 1);
    }
    /* a bit flip in one frame loses that frame only */
    len = 0;
    len += ca_encode_frame(&a, stream + len, sizeof stream - len);
    n = len;
    len += ca_encode_frame(&b, stream + len, sizeof stream - len);
    len += ca_encode_frame(&c, stream + len, sizeof stream - len);
    stream[n + 3] ^= 0x10;
    k = count_decoded(stream, len, got, 8);
    CHECK(k == 2 && got[0].body.ping.nonce == 111 && got[1].type == CA_MSG_ARM);
    /* every byte value (with zeros) as garbage never breaks the next frame */
    len = 0;
    for (i = 0; i < 256; i++) stream[len++] = (uint8_t)i;
    stream[len++] = 0x00;
    len += ca_encode_frame(&c, stream + len, sizeof stream - len);
    k = count_decoded(stream, len, got, 8);
    CHECK(k == 1 && got[0].type == CA_MSG_ARM);
}

/* ---- framer: the buffer API ------------------------------------------ */

/* What a framer reported, one record per event other than NONE. */
#define MAX_EVENTS 256
struct framer_log {
    int n;
    ca_frame_event ev[MAX_EVENTS];
    size_t out_len[MAX_EVENTS];
    uint8_t out[MAX_EVENTS][CA_MAX_MESSAGE_LEN];
};

static void log_event(struct framer_log *log, const ca_framer *f, ca_frame_event ev)
{
    if (ev == CA_FRAME_NONE || log->n >= MAX_EVENTS) return;
    log->ev[log->n] = ev;
    log->out_len[log->n] = ev == CA_FRAME_READY ? f->out_len : 0;
    if (ev == CA_FRAME_READY) memcpy(log->out[log->n], f->out, f->out_len);
    log->n++;
}

static void run_bytewise(ca_framer *f, const uint8_t *s, size_t len, struct framer_log *log)
{
    size_t i;
    ca_framer_init(f);
    log->n = 0;
    for (i = 0; i < len; i++) log_event(log, f, ca_framer_push(f, s[i]));
}

/* The stream in pieces of `chunk` bytes (the last one shorter), each piece
 * pushed with ca_framer_push_bytes until the framer has taken all of it. */
static int run_chunked(ca_framer *f, const uint8_t *s, size_t len, size_t chunk,
                       struct framer_log *log)
{
    size_t at = 0;
    ca_framer_init(f);
    log->n = 0;
    while (at < len) {
        size_t piece = len - at < chunk ? len - at : chunk;
        while (piece > 0) {
            ca_frame_event ev;
            size_t taken = ca_framer_push_bytes(f, s + at, piece, &ev);
            /* it stops just after a delimiter, or takes the whole piece */
            if (taken == 0 || taken > piece) return 0;
            if (ev != CA_FRAME_NONE && s[at + taken - 1u] != 0) return 0;
            if (ev == CA_FRAME_NONE && taken != piece) return 0;
            log_event(log, f, ev);
            at += taken;
            piece -= taken;
        }
    }
    return 1;
}

static int same_log(const struct framer_log *a, const struct framer_log *b)
{
    int i;
    if (a->n != b->n) return 0;
    for (i = 0; i < a->n; i++) {
        if (a->ev[i] != b->ev[i] || a->out_len[i] != b->out_len[i] ||
            memcmp(a->out[i], b->out[i], a->out_len[i]) != 0)
            return 0;
    }
    return 1;
}

static void test_framer_buffer_api(void)
{
    static uint8_t stream[16384];
    static struct framer_log by_byte, by_buffer;
    static const size_t chunks[] = {1, 2, 3, 5, 7, 13, 26, 64, 255, sizeof stream};
    ca_framer fb, fc;
    size_t len = 0, c, i;
    int k, n_valid = 0, ok;
    ca_msg a = mk(CA_MSG_PING, 1, 10);
    a.body.ping.nonce = 0xA5A5A5A5u;

    /* every valid vector's frame, in file order: READY with its message */
    for (k = 0; k < n_vectors; k++) {
        const struct vector *v = &vectors[k];
        if (strcmp(v->expect, "ok") != 0) continue;
        memcpy(stream + len, v->frame, (size_t)v->frame_len);
        len += (size_t)v->frame_len;
        n_valid++;
    }
    for (c = 0; c < sizeof chunks / sizeof chunks[0]; c++) {
        int j = 0, all = 1;
        ok = run_chunked(&fc, stream, len, chunks[c], &by_buffer);
        CHECKF(ok, "chunk %lu: push_bytes took a wrong count", (unsigned long)chunks[c]);
        CHECKF(by_buffer.n == n_valid && fc.frames == (uint32_t)n_valid,
               "chunk %lu: %d events for %d valid vectors", (unsigned long)chunks[c],
               by_buffer.n, n_valid);
        for (k = 0; k < n_vectors && j < by_buffer.n; k++) {
            const struct vector *v = &vectors[k];
            if (strcmp(v->expect, "ok") != 0) continue;
            all &= by_buffer.ev[j] == CA_FRAME_READY &&
                   by_buffer.out_len[j] == (size_t)v->msg_len &&
                   memcmp(by_buffer.out[j], v->msg, (size_t)v->msg_len) == 0;
            j++;
        }
        CHECKF(all, "chunk %lu: a frame's message differs from its vector",
               (unsigned long)chunks[c]);
    }

    /* then corruption: the invalid vectors, garbage, an empty frame, an
     * oversize frame, a bit flip, a zero inside a frame, a partial frame */
    for (k = 0; k < n_vectors; k++) {
        const struct vector *v = &vectors[k];
        if (strcmp(v->expect, "ok") == 0) continue;
        memcpy(stream + len, v->frame, (size_t)v->frame_len);
        len += (size_t)v->frame_len;
    }
    for (i = 0; i < 37; i++) stream[len++] = (uint8_t)(0x5A + i);
    stream[len++] = 0x00;
    stream[len++] = 0x00;
    for (i = 0; i < 300; i++) stream[len++] = 0x77;
    stream[len++] = 0x00;
    c = ca_encode_frame(&a, stream + len, sizeof stream - len);
    stream[len + 3] ^= 0x10;
    len += c;
    c = ca_encode_frame(&a, stream + len, sizeof stream - len);
    stream[len + 2] = 0x00;
    len += c;
    len += ca_encode_frame(&a, stream + len, sizeof stream - len);
    len += ca_encode_frame(&a, stream + len, sizeof stream - len) - 5u; /* cut short */

    run_bytewise(&fb, stream, len, &by_byte);
    CHECK(by_byte.n > n_valid + 4 && fb.oversize >= 1 && fb.cobs_errors >= 1 &&
          fb.raw_len > 0);
    CHECK(by_byte.ev[by_byte.n - 1] == CA_FRAME_READY &&
          by_byte.out_len[by_byte.n - 1] == ca_message_len(CA_MSG_PING));
    for (c = 0; c < sizeof chunks / sizeof chunks[0]; c++) {
        ok = run_chunked(&fc, stream, len, chunks[c], &by_buffer);
        CHECKF(ok, "chunk %lu: push_bytes took a wrong count", (unsigned long)chunks[c]);
        CHECKF(same_log(&by_byte, &by_buffer),
               "chunk %lu: events differ from the byte API", (unsigned long)chunks[c]);
        CHECKF(fc.frames == fb.frames && fc.oversize == fb.oversize &&
                   fc.cobs_errors == fb.cobs_errors && fc.raw_len == fb.raw_len &&
                   fc.overflow == fb.overflow && fc.run == fb.run && fc.out_len == fb.out_len &&
                   memcmp(fc.out, fb.out, fb.out_len) == 0,
               "chunk %lu: framer state differs from the byte API", (unsigned long)chunks[c]);
    }

    /* no bytes: nothing taken, nothing changed */
    {
        ca_frame_event ev = CA_FRAME_READY;
        size_t before = fc.raw_len;
        CHECK(ca_framer_push_bytes(&fc, stream, 0, &ev) == 0 && ev == CA_FRAME_NONE &&
              fc.raw_len == before);
    }
    /* two frames in one buffer: it stops after the first delimiter */
    {
        uint8_t two[2 * CA_MAX_WIRE_LEN];
        size_t n1 = ca_encode_frame(&a, two, sizeof two), n2, t;
        ca_frame_event ev;
        n2 = ca_encode_frame(&a, two + n1, sizeof two - n1);
        ca_framer_init(&fc);
        t = ca_framer_push_bytes(&fc, two, n1 + n2, &ev);
        CHECK(t == n1 && ev == CA_FRAME_READY && fc.frames == 1);
        t = ca_framer_push_bytes(&fc, two + n1, n2, &ev);
        CHECK(t == n2 && ev == CA_FRAME_READY && fc.frames == 2);
    }
}

static void test_wrong_length_rejected(void)
{
    static const uint8_t types[] = {CA_MSG_HELLO, CA_MSG_HELLO_ACK, CA_MSG_ARM,
                                    CA_MSG_DISARM, CA_MSG_COMMAND, CA_MSG_TELEMETRY,
                                    CA_MSG_FAULT, CA_MSG_PING, CA_MSG_PONG};
    static const size_t lens[] = {16, 27, 12, 12, 24, 61, 17, 16, 16};
    size_t t, len;
    for (t = 0; t < sizeof types; t++) {
        int bad = 0;
        CHECK(ca_message_len(types[t]) == lens[t]);
        for (len = 0; len <= CA_MAX_MESSAGE_LEN + 4u; len++) {
            uint8_t b[80];
            ca_msg m;
            ca_err e, want;
            uint32_t c;
            memset(b, 0x5A, sizeof b);
            b[0] = CA_PROTO_VERSION;
            b[1] = types[t];
            if (len >= 4) {
                c = ca_crc32c(b, len - 4u);
                b[len - 4] = (uint8_t)c;
                b[len - 3] = (uint8_t)(c >> 8);
                b[len - 2] = (uint8_t)(c >> 16);
                b[len - 1] = (uint8_t)(c >> 24);
            }
            e = ca_decode(b, len, &m);
            want = len < CA_MIN_MESSAGE_LEN ? CA_ERR_TOO_SHORT
                   : len == lens[t]         ? CA_OK
                                            : CA_ERR_BAD_LENGTH;
            if (e != want) {
                bad++;
                fprintf(stderr, "type %u len %u: got %s\n", types[t], (unsigned)len, err_name(e));
            }
        }
        CHECK(bad == 0);
    }
    CHECK(ca_message_len(0x00) == 0 && ca_message_len(0x0A) == 0 && ca_message_len(0xFF) == 0);
}


/* ---- randomised corruption (xorshift PRNG, fixed seed) -------------- */

static uint32_t rng_state = 0xC00BA7u;

static uint32_t rnd(void)
{
    uint32_t x = rng_state;
    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    rng_state = x;
    return x;
}

static ca_msg random_msg(void)
{
    static const uint8_t types[] = {CA_MSG_HELLO, CA_MSG_HELLO_ACK, CA_MSG_ARM,
                                    CA_MSG_DISARM, CA_MSG_COMMAND, CA_MSG_TELEMETRY,
                                    CA_MSG_FAULT, CA_MSG_PING, CA_MSG_PONG};
    uint8_t raw[CA_MAX_MESSAGE_LEN];
    ca_msg m;
    size_t n, i;
    uint32_t c;
    /* random payload bytes with a correct header and CRC, then decode:
     * this exercises every field without a per-type generator */
    raw[0] = (uint8_t)(0x10u | (rnd() & 0x0Fu));
    raw[1] = types[rnd() % sizeof types];
    n = ca_message_len(raw[1]);
    for (i = 2; i + 4u < n; i++) {
        uint32_t r = rnd();
        raw[i] = (r & 0x100u) ? (uint8_t)(r & 0x03u) : (uint8_t)r; /* many small bytes */
    }
    c = ca_crc32c(raw, n - 4u);
    raw[n - 4] = (uint8_t)c;
    raw[n - 3] = (uint8_t)(c >> 8);
    raw[n - 2] = (uint8_t)(c >> 16);
    raw[n - 1] = (uint8_t)(c >> 24);
    memset(&m, 0, sizeof m);
    if (ca_decode(raw, n, &m) != CA_OK) m.type = 0;
    return m;
}

static int same_msg(const ca_msg *a, const ca_msg *b)
{
    uint8_t x[CA_MAX_MESSAGE_LEN], y[CA_MAX_MESSAGE_LEN];
    size_t nx = ca_encode(a, x, sizeof x), ny = ca_encode(b, y, sizeof y);
    return nx != 0 && nx == ny && memcmp(x, y, nx) == 0;
}

/* prev | corrupted cur | next: whatever decodes must be an in-order
 * subsequence of what was sent, and prev must always decode. One million
 * trials (about 3 s with the sanitizers): enough that cutting the CRC check
 * to 16 bits makes this test fail, as checked when it was written. The
 * emulated Cortex-M3 runs fewer (firmware/Makefile sets
 * CA_TEST_CORRUPTION_TRIALS): there the test shows the same code behaves
 * the same, and the host run keeps the full strength. */
#ifndef CA_TEST_CORRUPTION_TRIALS
#define CA_TEST_CORRUPTION_TRIALS 1000000
#endif

static void test_random_corruption(void)
{
    const int trials = CA_TEST_CORRUPTION_TRIALS;
    int t, bad_forged = 0, bad_prev = 0, bad_gen = 0;
    for (t = 0; t < trials; t++) {
        ca_msg sent[3], got[8];
        uint8_t stream[4 * CA_MAX_WIRE_LEN + 64], cur[CA_MAX_WIRE_LEN + 32];
        size_t len = 0, cn, i;
        int k, e, edits, g, s;
        for (k = 0; k < 3; k++) {
            sent[k] = random_msg();
            if (sent[k].type == 0) bad_gen++;
        }
        len += ca_encode_frame(&sent[0], stream, sizeof stream);
        cn = ca_encode_frame(&sent[1], cur, sizeof cur);
        edits = (rnd() & 1u) ? 1 : (int)(2u + rnd() % 9u);
        for (e = 0; e < edits && cn > 0; e++) {
            size_t at = rnd() % cn;
            switch (rnd() % 8u) {
            case 5: /* drop */
                memmove(cur + at, cur + at + 1, cn - at - 1u);
                cn--;
                break;
            case 6: /* insert */
                if (cn < sizeof cur) {
                    memmove(cur + at + 1, cur + at, cn - at);
                    cur[at] = (uint8_t)rnd();
                    cn++;
                }
                break;
            case 7: /* duplicate */
                if (cn < sizeof cur) {
                    memmove(cur + at + 1, cur + at, cn - at);
                    cn++;
                }
                break;
            default: /* bit flip */
                cur[at] ^= (uint8_t)(1u << (rnd() % 8u));
                break;
            }
        }
        memcpy(stream + len, cur, cn);
        len += cn;
        len += ca_encode_frame(&sent[2], stream + len, sizeof stream - len);
        g = count_decoded(stream, len, got, 8);
        /* subsequence check */
        s = 0;
        for (i = 0; i < (size_t)g; i++) {
            while (s < 3 && !same_msg(&got[i], &sent[s])) s++;
            if (s == 3) {
                bad_forged++;
                break;
            }
            s++;
        }
        if (g < 1 || !same_msg(&got[0], &sent[0])) bad_prev++;
    }
    CHECKF(bad_gen == 0, "%d generated messages invalid", bad_gen);
    CHECKF(bad_forged == 0, "%d forged or altered messages in %d trials", bad_forged, trials);
    CHECKF(bad_prev == 0, "%d trials lost the frame before the corruption", bad_prev);
}

/* Random bytes (zeros included) into the framer and decoder: no crash, no
 * out-of-bounds access (the sanitizers watch), counters consistent. */
static void test_random_bytes(void)
{
    ca_framer f;
    long i, events = 0;
    ca_framer_init(&f);
    for (i = 0; i < 2000000L; i++) {
        uint32_t r = rnd();
        uint8_t b = (r & 0x70000u) == 0 ? 0 : (uint8_t)r;
        ca_frame_event ev = ca_framer_push(&f, b);
        if (ev != CA_FRAME_NONE) {
            events++;
            if (ev == CA_FRAME_READY) {
                ca_msg m;
                (void)ca_decode(f.out, f.out_len, &m);
                (void)ca_decode_frame(f.out, f.out_len, &m);
            }
        }
        if (f.raw_len > CA_MAX_FRAME_LEN) break;
    }
    CHECK(f.raw_len <= CA_MAX_FRAME_LEN);
    CHECK((long)(f.frames + f.oversize + f.cobs_errors) == events);
    CHECK(events > 1000);
}

/* The framer against the receiver rules of docs/protocol.md done the plain
 * way: keep a frame's wire bytes, more than CA_MAX_FRAME_LEN of them is one
 * oversize error, an empty frame is skipped, and a complete frame is
 * COBS-decoded by ca_cobs_decode. Random frames of 0 to 70 bytes, their
 * bytes mostly small (so that blocks end inside frames and runs past
 * them), some 0xFF; the framer is fed byte by byte. */
static void test_framer_against_buffered_decode(void)
{
    ca_framer f;
    uint8_t frame[80], want[80];
    int trial, bad = 0, ready = 0, over = 0, cobs = 0;
    ca_framer_init(&f);
    for (trial = 0; trial < 200000; trial++) {
        size_t len = rnd() % 71u, i, want_len = 0;
        ca_frame_event got = CA_FRAME_NONE, expect;
        for (i = 0; i < len; i++) {
            uint32_t r = rnd();
            frame[i] = (r & 0x300u) == 0 ? 0xFF : (uint8_t)(1u + (r & 0x0Fu));
        }
        if (len == 0) {
            expect = CA_FRAME_NONE;
        } else if (len > CA_MAX_FRAME_LEN) {
            expect = CA_FRAME_ERR_OVERSIZE;
        } else if (ca_cobs_decode(frame, len, want, sizeof want, &want_len) == CA_OK) {
            expect = CA_FRAME_READY;
        } else {
            expect = CA_FRAME_ERR_COBS;
        }
        for (i = 0; i < len; i++) {
            if (ca_framer_push(&f, frame[i]) != CA_FRAME_NONE) bad++;
        }
        got = ca_framer_push(&f, 0x00);
        if (got != expect ||
            (got == CA_FRAME_READY &&
             (f.out_len != want_len || memcmp(f.out, want, want_len) != 0)))
            bad++;
        ready += got == CA_FRAME_READY;
        over += got == CA_FRAME_ERR_OVERSIZE;
        cobs += got == CA_FRAME_ERR_COBS;
    }
    CHECKF(bad == 0 && ready > 1000 && over > 1000 && cobs > 1000,
           "%d frames differ from the buffered decode (%d ready, %d oversize, %d COBS errors)",
           bad, ready, over, cobs);
    /* the size limit exactly: 65 wire bytes decode, 66 are oversize */
    {
        uint8_t ok[CA_MAX_FRAME_LEN + 1];
        size_t i;
        ca_frame_event e65 = CA_FRAME_NONE, e66 = CA_FRAME_NONE;
        ok[0] = (uint8_t)CA_MAX_FRAME_LEN;
        for (i = 1; i <= CA_MAX_FRAME_LEN; i++) ok[i] = (uint8_t)i;
        ca_framer_init(&f);
        for (i = 0; i < CA_MAX_FRAME_LEN; i++) (void)ca_framer_push(&f, ok[i]);
        e65 = ca_framer_push(&f, 0x00);
        CHECK(e65 == CA_FRAME_READY && f.out_len == CA_MAX_MESSAGE_LEN &&
              memcmp(f.out, ok + 1, CA_MAX_MESSAGE_LEN) == 0);
        ok[0] = (uint8_t)(CA_MAX_FRAME_LEN + 1u);
        for (i = 0; i <= CA_MAX_FRAME_LEN; i++) (void)ca_framer_push(&f, ok[i]);
        e66 = ca_framer_push(&f, 0x00);
        CHECK(e66 == CA_FRAME_ERR_OVERSIZE && f.oversize == 1 && f.raw_len == 0);
    }
}

/* ---- device scenarios -------------------------------------------- */

struct host {
    uint16_t seq;
};

static ca_msg hmsg(struct host *h, uint8_t type)
{
    return mk(type, h->seq++, 0);
}

static ca_msg hcmd(struct host *h, int16_t v)
{
    ca_msg m = hmsg(h, CA_MSG_COMMAND);
    int j;
    for (j = 0; j < CA_JOINTS; j++) m.body.command.duty[j] = v;
    return m;
}

static int outputs_all(const ca_device *d, int16_t v)
{
    int j;
    for (j = 0; j < CA_JOINTS; j++)
        if (d->outputs[j] != v) return 0;
    return 1;
}

static void arm_at(ca_device *d, struct host *h, uint32_t t)
{
    ca_replies r;
    ca_msg m = hmsg(h, CA_MSG_HELLO);
    m.body.hello.host_id = 7;
    ca_device_init(d, NULL);
    ca_device_on_message(d, t, &m, ADC, &r);
    m = hmsg(h, CA_MSG_ARM);
    ca_device_on_message(d, t, &m, ADC, &r);
}

static void test_handshake(void)
{
    ca_device d;
    ca_replies r;
    struct host h = {0};
    ca_msg m = hmsg(&h, CA_MSG_HELLO);
    m.body.hello.host_id = 0xABCD;
    ca_device_init(&d, NULL);
    CHECK(d.state == CA_DISCONNECTED);
    ca_device_on_message(&d, 5, &m, ADC, &r);
    CHECK(r.count == 1 && r.msg[0].type == CA_MSG_HELLO_ACK);
    CHECK(r.msg[0].version == CA_PROTO_VERSION && r.msg[0].timestamp_us == 5);
    CHECK(r.msg[0].body.hello_ack.result == CA_HELLO_ACCEPTED);
    CHECK(r.msg[0].body.hello_ack.joint_count == 6 && r.msg[0].body.hello_ack.adc_bits == 12 &&
          r.msg[0].body.hello_ack.pwm_bits == 12 && r.msg[0].body.hello_ack.watchdog_ms == 50 &&
          r.msg[0].body.hello_ack.max_command_rate_hz == 1000);
    CHECK(r.msg[0].body.hello_ack.host_id == 0xABCD);
    CHECK(d.state == CA_HANDSHAKEN);
}

static void test_arm_and_command(void)
{
    ca_device d;
    ca_replies r;
    struct host h = {0};
    ca_msg m;
    static const int16_t duty[6] = {1000, -1000, 0, 32767, -32767, -32768};
    int j;
    arm_at(&d, &h, 0);
    CHECK(d.state == CA_ARMED);
    m = hmsg(&h, CA_MSG_COMMAND);
    for (j = 0; j < 6; j++) m.body.command.duty[j] = duty[j];
    ca_device_on_message(&d, 1000, &m, ADC, &r);
    CHECK(r.count == 1 && r.msg[0].type == CA_MSG_TELEMETRY);
    CHECK(r.msg[0].body.telemetry.ack_seq == m.seq);
    CHECK((r.msg[0].body.telemetry.status & (CA_STATUS_ARMED | CA_STATUS_HANDSHAKEN)) ==
          (CA_STATUS_ARMED | CA_STATUS_HANDSHAKEN));
    CHECK(!(r.msg[0].body.telemetry.status & CA_STATUS_REJECTED));
    CHECK(d.outputs[0] == 1000 && d.outputs[1] == -1000 && d.outputs[3] == 32767);
    CHECK(d.outputs[5] == -32767); /* -32768 clamped */
    CHECK(memcmp(r.msg[0].body.telemetry.applied, d.outputs, sizeof d.outputs) == 0);
    CHECK(memcmp(r.msg[0].body.telemetry.adc, ADC, sizeof ADC) == 0);
}

static void test_rejected_without_handshake(void)
{
    ca_device d;
    ca_replies r;
    struct host h = {0};
    ca_msg m;
    ca_device_init(&d, NULL);
    m = hmsg(&h, CA_MSG_ARM);
    ca_device_on_message(&d, 0, &m, ADC, &r);
    CHECK(r.count == 1 && (r.msg[0].body.telemetry.status & CA_STATUS_REJECTED));
    CHECK(d.state == CA_DISCONNECTED);
    m = hcmd(&h, 500);
    ca_device_on_message(&d, 0, &m, ADC, &r);
    CHECK(r.count == 1 && (r.msg[0].body.telemetry.status & CA_STATUS_REJECTED));
    CHECK(outputs_all(&d, 0));
}

static void test_watchdog(void)
{
    ca_device d;
    ca_replies r;
    struct host h = {0};
    ca_msg m;
    arm_at(&d, &h, 0);
    m = hcmd(&h, 2000);
    ca_device_on_message(&d, 10000, &m, ADC, &r);
    ca_device_tick(&d, 59999, &r);
    CHECK(r.count == 0 && outputs_all(&d, 2000) && d.state == CA_ARMED);
    ca_device_tick(&d, 60000, &r);
    CHECK(r.count == 1 && r.msg[0].type == CA_MSG_FAULT);
    CHECK(r.msg[0].body.fault.code == CA_FAULT_LINK_WATCHDOG && r.msg[0].body.fault.detail == 50000);
    CHECK(outputs_all(&d, 0));
    CHECK(d.state == CA_DISCONNECTED && d.fault == CA_FAULT_LINK_WATCHDOG);
    CHECK((ca_device_status(&d) & (CA_STATUS_FAULT_LATCHED | CA_STATUS_WATCHDOG_TRIPPED)) ==
          (CA_STATUS_FAULT_LATCHED | CA_STATUS_WATCHDOG_TRIPPED));
    CHECK(!(ca_device_status(&d) & CA_STATUS_ARMED));
    ca_device_tick(&d, 70000, &r);
    CHECK(r.count == 0);
    /* steady commands every 49 ms keep it armed */
    {
        uint32_t k;
        int ok = 1;
        arm_at(&d, &h, 0);
        for (k = 1; k <= 100; k++) {
            m = hcmd(&h, 1);
            ca_device_on_message(&d, k * 49000u, &m, ADC, &r);
            if (r.count != 1 || !(r.msg[0].body.telemetry.status & CA_STATUS_ARMED)) ok = 0;
        }
        CHECK(ok);
    }
    /* a late command trips first and is rejected */
    arm_at(&d, &h, 0);
    m = hcmd(&h, 3);
    ca_device_on_message(&d, 50000, &m, ADC, &r);
    CHECK(r.count == 2 && r.msg[0].type == CA_MSG_FAULT && r.msg[1].type == CA_MSG_TELEMETRY);
    CHECK(r.count == 2 && (r.msg[1].body.telemetry.status & CA_STATUS_REJECTED));
    CHECK(outputs_all(&d, 0));
    /* across the 32-bit microsecond wrap */
    arm_at(&d, &h, 0xFFFFFFFFu - 20000u);
    ca_device_tick(&d, (uint32_t)(0xFFFFFFFFu - 20000u + 49999u), &r);
    CHECK(r.count == 0 && d.state == CA_ARMED);
    ca_device_tick(&d, (uint32_t)(0xFFFFFFFFu - 20000u + 50000u), &r);
    CHECK(r.count == 1 && d.state == CA_DISCONNECTED);
}

static void test_version_mismatch(void)
{
    ca_device d;
    ca_replies r;
    ca_msg m = mk(CA_MSG_HELLO, 0, 0);
    uint8_t frame[CA_MAX_WIRE_LEN];
    size_t n;
    ca_device_init(&d, NULL);
    m.version = 0x20;
    m.body.hello.host_id = 1;
    /* a major-2 Hello still decodes (frozen layout) and is refused */
    n = ca_encode_frame(&m, frame, sizeof frame);
    CHECK(n > 0 && ca_decode_frame(frame, n, &m) == CA_OK && m.version == 0x20);
    ca_device_on_message(&d, 0, &m, ADC, &r);
    CHECK(r.count == 1 && r.msg[0].type == CA_MSG_HELLO_ACK);
    CHECK(r.msg[0].body.hello_ack.result == CA_HELLO_REFUSED_VERSION);
    CHECK(r.msg[0].version == CA_PROTO_VERSION);
    CHECK(d.state == CA_DISCONNECTED);
    m = mk(CA_MSG_ARM, 1, 0);
    ca_device_on_message(&d, 0, &m, ADC, &r);
    CHECK(d.state == CA_DISCONNECTED && (r.msg[0].body.telemetry.status & CA_STATUS_REJECTED));
    /* minor differences are fine */
    m = mk(CA_MSG_HELLO, 2, 0);
    m.version = 0x19;
    ca_device_on_message(&d, 0, &m, ADC, &r);
    CHECK(r.msg[0].body.hello_ack.result == CA_HELLO_ACCEPTED && d.state == CA_HANDSHAKEN);
    /* a mismatched Hello while armed disarms */
    {
        struct host h = {0};
        arm_at(&d, &h, 0);
        m = hcmd(&h, 5);
        ca_device_on_message(&d, 1, &m, ADC, &r);
        m = mk(CA_MSG_HELLO, 99, 0);
        m.version = 0x30;
        ca_device_on_message(&d, 2, &m, ADC, &r);
        CHECK(d.state == CA_DISCONNECTED && outputs_all(&d, 0));
    }
}

static void test_rearm_needs_fresh_hello(void)
{
    ca_device d;
    ca_replies r;
    struct host h = {0};
    ca_msg m;
    arm_at(&d, &h, 0);
    ca_device_tick(&d, 50000, &r);
    CHECK(d.fault == CA_FAULT_LINK_WATCHDOG);
    m = hmsg(&h, CA_MSG_ARM);
    ca_device_on_message(&d, 60000, &m, ADC, &r);
    CHECK(r.count == 1 && (r.msg[0].body.telemetry.status & CA_STATUS_REJECTED) &&
          (r.msg[0].body.telemetry.status & CA_STATUS_FAULT_LATCHED) && d.state != CA_ARMED);
    m = hmsg(&h, CA_MSG_HELLO);
    ca_device_on_message(&d, 61000, &m, ADC, &r);
    CHECK(d.state == CA_HANDSHAKEN && d.fault == CA_FAULT_LINK_WATCHDOG);
    m = hcmd(&h, 9);
    ca_device_on_message(&d, 61000, &m, ADC, &r);
    CHECK((r.msg[0].body.telemetry.status & CA_STATUS_FAULT_LATCHED) && outputs_all(&d, 0));
    m = hmsg(&h, CA_MSG_ARM);
    ca_device_on_message(&d, 62000, &m, ADC, &r);
    CHECK(d.state == CA_ARMED && d.fault == CA_FAULT_NONE);
    CHECK(!(r.msg[0].body.telemetry.status & CA_STATUS_FAULT_LATCHED) &&
          r.msg[0].body.telemetry.fault_code == CA_FAULT_NONE);
    m = hcmd(&h, 9);
    ca_device_on_message(&d, 63000, &m, ADC, &r);
    CHECK(outputs_all(&d, 9));
}

static void test_fault_latched_until_rearmed(void)
{
    ca_device d;
    ca_replies r;
    struct host h = {0};
    ca_msg m;
    arm_at(&d, &h, 0);
    m = hcmd(&h, 100);
    ca_device_on_message(&d, 1000, &m, ADC, &r);
    ca_device_raise_fault(&d, 2000, CA_FAULT_DRIVER, 4, &r);
    CHECK(r.count == 1 && r.msg[0].type == CA_MSG_FAULT && r.msg[0].body.fault.code == CA_FAULT_DRIVER &&
          r.msg[0].body.fault.detail == 4);
    CHECK(outputs_all(&d, 0) && d.state == CA_DISCONNECTED);
    m = hmsg(&h, CA_MSG_HELLO);
    ca_device_on_message(&d, 3000, &m, ADC, &r);
    m = hcmd(&h, 1);
    ca_device_on_message(&d, 3000, &m, ADC, &r);
    CHECK(r.msg[0].body.telemetry.fault_code == CA_FAULT_DRIVER);
    CHECK(!(r.msg[0].body.telemetry.status & CA_STATUS_WATCHDOG_TRIPPED));
    m = hmsg(&h, CA_MSG_ARM);
    ca_device_on_message(&d, 4000, &m, ADC, &r);
    CHECK(r.msg[0].body.telemetry.fault_code == CA_FAULT_NONE && d.state == CA_ARMED);
}

static void test_disarm_and_hello_while_armed(void)
{
    ca_device d;
    ca_replies r;
    struct host h = {0};
    ca_msg m;
    arm_at(&d, &h, 0);
    m = hcmd(&h, 7);
    ca_device_on_message(&d, 1, &m, ADC, &r);
    m = hmsg(&h, CA_MSG_DISARM);
    ca_device_on_message(&d, 2, &m, ADC, &r);
    CHECK(r.count == 1 && !(r.msg[0].body.telemetry.status & CA_STATUS_ARMED) &&
          (r.msg[0].body.telemetry.status & CA_STATUS_HANDSHAKEN));
    CHECK(d.state == CA_HANDSHAKEN && outputs_all(&d, 0));
    ca_device_tick(&d, 10000000u, &r);
    CHECK(r.count == 0 && d.fault == CA_FAULT_NONE);
    arm_at(&d, &h, 0);
    m = hcmd(&h, 7);
    ca_device_on_message(&d, 1, &m, ADC, &r);
    m = hmsg(&h, CA_MSG_HELLO);
    ca_device_on_message(&d, 2, &m, ADC, &r);
    CHECK(d.state == CA_HANDSHAKEN && outputs_all(&d, 0));
}

static void test_sequence_and_ping(void)
{
    ca_device d;
    ca_replies r;
    struct host h = {0};
    ca_msg m1, m;
    arm_at(&d, &h, 0);
    m1 = hcmd(&h, 1);
    ca_device_on_message(&d, 1, &m1, ADC, &r);
    h.seq = (uint16_t)(h.seq + 3u);
    m = hcmd(&h, 2);
    ca_device_on_message(&d, 2, &m, ADC, &r);
    CHECK(r.count == 1 && r.msg[0].body.telemetry.counters.seq_gaps == 3);
    ca_device_on_message(&d, 3, &m1, ADC, &r); /* stale replay */
    CHECK(r.count == 0 && outputs_all(&d, 2) && d.counters.seq_gaps == 4);
    ca_device_on_message(&d, 49000, &m1, ADC, &r); /* does not feed the watchdog */
    ca_device_tick(&d, 50002, &r);
    CHECK(r.count == 1 && r.msg[0].type == CA_MSG_FAULT);
    /* wrap of the host sequence is not a gap */
    h.seq = 0xFFFE;
    arm_at(&d, &h, 0);
    m = hcmd(&h, 1);
    ca_device_on_message(&d, 0, &m, ADC, &r);
    CHECK(r.msg[0].body.telemetry.ack_seq == 0 && r.msg[0].body.telemetry.counters.seq_gaps == 0);
    /* ping in any state */
    ca_device_init(&d, NULL);
    m = mk(CA_MSG_PING, 0, 0);
    m.body.ping.nonce = 77;
    ca_device_on_message(&d, 0, &m, ADC, &r);
    CHECK(r.count == 1 && r.msg[0].type == CA_MSG_PONG && r.msg[0].body.ping.nonce == 77);
}

static void test_frames_count_errors(void)
{
    ca_device d;
    ca_replies r;
    ca_framer f;
    struct host h = {0};
    uint8_t wire[512], raw[64];
    size_t len = 0, i, n;
    ca_msg m;
    int replies = 0;
    uint32_t c;
    ca_device_init(&d, NULL);
    m = hmsg(&h, CA_MSG_HELLO);
    len += ca_encode_frame(&m, wire + len, sizeof wire - len);
    m = hmsg(&h, CA_MSG_ARM);
    len += ca_encode_frame(&m, wire + len, sizeof wire - len);
    m = hcmd(&h, 999); /* CRC error */
    n = ca_encode(&m, raw, sizeof raw);
    raw[10] ^= 0x04;
    len += ca_cobs_encode(raw, n, wire + len, sizeof wire - len);
    wire[len++] = 0;
    m = hcmd(&h, 5); /* length error: truncated with a valid CRC */
    n = ca_encode(&m, raw, sizeof raw);
    c = ca_crc32c(raw, 16);
    raw[16] = (uint8_t)c;
    raw[17] = (uint8_t)(c >> 8);
    raw[18] = (uint8_t)(c >> 16);
    raw[19] = (uint8_t)(c >> 24);
    len += ca_cobs_encode(raw, 20, wire + len, sizeof wire - len);
    wire[len++] = 0;
    wire[len++] = 0x07; /* COBS error */
    wire[len++] = 0x01;
    wire[len++] = 0x00;
    m = hcmd(&h, 42);
    len += ca_encode_frame(&m, wire + len, sizeof wire - len);
    ca_framer_init(&f);
    for (i = 0; i < len; i++) {
        ca_frame_event ev = ca_framer_push(&f, wire[i]);
        if (ev == CA_FRAME_READY) {
            ca_device_on_frame(&d, 100, f.out, f.out_len, ADC, &r);
            replies += r.count;
        } else if (ev != CA_FRAME_NONE) {
            ca_device_on_frame_error(&d, 100, &r);
            replies += r.count;
        }
    }
    CHECK(outputs_all(&d, 42));
    CHECK(d.counters.crc_errors == 1 && d.counters.length_errors == 1 &&
          d.counters.framing_errors == 1);
    CHECK(d.counters.seq_gaps == 2);
    CHECK(replies == 3);
}

static void test_duty_to_pwm(void)
{
    uint16_t c;
    bool rev;
    ca_duty_to_pwm(0, 12, &c, &rev);
    CHECK(c == 0 && !rev);
    ca_duty_to_pwm(32767, 12, &c, &rev);
    CHECK(c == 4095 && !rev);
    ca_duty_to_pwm(-32767, 12, &c, &rev);
    CHECK(c == 4095 && rev);
    ca_duty_to_pwm(-32768, 12, &c, &rev);
    CHECK(c == 4095 && rev);
    ca_duty_to_pwm(16384, 12, &c, &rev);
    CHECK(c == 2048 && !rev);
    ca_duty_to_pwm(-8, 12, &c, &rev);
    CHECK(c == 1 && rev);
    ca_duty_to_pwm(1, 12, &c, &rev);
    CHECK(c == 0);
    ca_duty_to_pwm(32767, 8, &c, &rev);
    CHECK(c == 255);
    ca_duty_to_pwm(32767, 16, &c, &rev);
    CHECK(c == 65535);
}

int main(int argc, char **argv)
{
    const char *path = argc > 1 ? argv[1] : "test_vectors/vectors.txt";
    if (load_vectors(path) != 0) {
        failed++;
    } else {
        test_vectors_both_ways();
        test_hand_built_vectors();
        test_framer_buffer_api();
    }
    test_crc();
    test_cobs();
    test_resync_after_garbage();
    test_wrong_length_rejected();
    test_random_corruption();
    test_random_bytes();
    test_framer_against_buffered_decode();
    test_handshake();
    test_arm_and_command();
    test_rejected_without_handshake();
    test_watchdog();
    test_version_mismatch();
    test_rearm_needs_fresh_hello();
    test_fault_latched_until_rearmed();
    test_disarm_and_hello_while_armed();
    test_sequence_and_ping();
    test_frames_count_errors();
    test_duty_to_pwm();
    printf("%d vectors loaded from %s\n", n_vectors, path);
    printf("%d passed, %d failed\n", passed, failed);
    return failed == 0 ? 0 : 1;
}
