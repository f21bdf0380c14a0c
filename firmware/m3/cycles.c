/*
 * Instruction counts of the protocol work of one 1 kHz control cycle on
 * the Cortex-M3, run under QEMU. Built and run by `make -C firmware
 * cycles-m3`; m3/cycle_model.py turns the counts and the trace into cycles
 * at the Due's 84 MHz.
 *
 * The work measured is what the sketch does for one Command: push its wire
 * bytes, read in one piece, through the framer (which COBS-decodes them as
 * they arrive), ca_decode (CRC check, fields), the state machine
 * (ca_device_on_message, which builds the Telemetry reply), and
 * ca_encode_frame of that Telemetry.
 *
 * Two modes, by the first argument after the program name:
 * - none: counting, under -icount shift=0 (the virtual clock advances 1 ns
 *   per instruction executed). SysTick counts the processor clock
 *   (CLKSOURCE = 1); under -icount its ticks are a fixed number of
 *   instructions, calibrated here with a loop of known length. (On the Due
 *   the same reads count cycles.) Each operation runs REPS times between
 *   two SysTick reads; the same loop around an empty function is
 *   subtracted. Prints one line per operation: its name and instructions.
 * - "trace": each operation runs once (the state machine REPS times, so
 *   that it ends in the counting run's state), for QEMU's execution trace
 *   (-singlestep -d exec,cpu,nochain), from which the model takes the
 *   instructions executed, the branches taken and the addresses read.
 */
#include "../cooparm_due/device.h"
#include "../cooparm_due/protocol.h"

#include <stdio.h>
#include <string.h>

#define REPS 256u

/* SysTick (ARMv7-M Architecture Reference Manual, B3.3). */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_CSR_ENABLE (1u << 0)
#define SYST_CSR_CLKSOURCE_CPU (1u << 2)
#define SYST_MASK 0x00FFFFFFu

typedef void (*op_fn)(uint32_t i);

static uint32_t ticks(op_fn op, uint32_t reps)
{
    uint32_t i, t0, t1;
    t0 = SYST_CVR;
    for (i = 0; i < reps; i++) {
        op(i);
    }
    t1 = SYST_CVR;
    return (t0 - t1) & SYST_MASK; /* a down-counter */
}

/* One instruction: the return. */
__attribute__((naked, noinline)) static void op_nothing(uint32_t i)
{
    (void)i;
    __asm__ volatile("bx lr");
}

/* 1 + 2 * 250 + 1 instructions: the calibration. */
#define CALIB_INSNS 502u
__attribute__((naked, noinline)) static void op_calibrate(uint32_t i)
{
    (void)i;
    __asm__ volatile("movs r0, #250\n"
                     "1:\n\t"
                     "subs r0, #1\n\t"
                     "bne 1b\n\t"
                     "bx lr");
}

static const int16_t DUTY[CA_JOINTS] = {1200, -3400, 32767, -32767, 0, 77};
static const uint16_t ADC[CA_JOINTS] = {100, 2000, 4095, 0, 1234, 3210};

static uint8_t cmd_wire[CA_MAX_WIRE_LEN];
static size_t cmd_wire_len;
static ca_framer framer;
static ca_msg decoded;
static ca_err decode_result;
static ca_device dev;
static ca_msg commands[REPS];
static ca_replies replies;
static uint8_t tx[CA_MAX_WIRE_LEN];
static size_t tx_len;

/* As the sketch does with the bytes one pass of its loop reads: all of
 * them to the framer, in the pieces it takes up to each frame's end. */
__attribute__((noinline)) static void op_framer(uint32_t i)
{
    const uint8_t *p = cmd_wire;
    size_t left = cmd_wire_len;
    (void)i;
    while (left > 0) {
        ca_frame_event ev;
        size_t taken = ca_framer_push_bytes(&framer, p, left, &ev);
        p += taken;
        left -= taken;
    }
}

__attribute__((noinline)) static void op_decode(uint32_t i)
{
    (void)i;
    decode_result = ca_decode(framer.out, framer.out_len, &decoded);
}

__attribute__((noinline)) static void op_device(uint32_t i)
{
    ca_device_on_message(&dev, (i + 1u) * 1000u, &commands[i], ADC, &replies);
}

__attribute__((noinline)) static void op_encode(uint32_t i)
{
    (void)i;
    tx_len = ca_encode_frame(&replies.msg[0], tx, sizeof tx);
}

static ca_msg command(uint16_t seq)
{
    ca_msg m;
    memset(&m, 0, sizeof m);
    m.version = CA_PROTO_VERSION;
    m.type = CA_MSG_COMMAND;
    m.seq = seq;
    m.timestamp_us = 1000u * seq;
    memcpy(m.body.command.duty, DUTY, sizeof DUTY);
    return m;
}

/* Brings dev to Armed the way a host does: Hello, then Arm. */
static int arm_device(void)
{
    ca_msg m;
    memset(&m, 0, sizeof m);
    m.version = CA_PROTO_VERSION;
    m.type = CA_MSG_HELLO;
    m.seq = 0;
    ca_device_init(&dev, NULL);
    ca_device_on_message(&dev, 0, &m, ADC, &replies);
    m.type = CA_MSG_ARM;
    m.seq = 1;
    ca_device_on_message(&dev, 0, &m, ADC, &replies);
    return dev.state == CA_ARMED;
}

/* Instructions per call of op, from REPS calls each: its ticks less the
 * empty loop's (base), scaled by the calibration's (calib less base ticks
 * for CALIB_INSNS - 1 instructions a call), plus op_nothing's one. */
static uint32_t instructions(op_fn op, uint32_t base, uint32_t calib)
{
    uint64_t num = (uint64_t)(ticks(op, REPS) - base) * (CALIB_INSNS - 1u);
    uint64_t den = calib - base;
    return (uint32_t)((num + den / 2u) / den) + 1u;
}

/* The operations measured, in the order of one control cycle. The names
 * are the functions' own: the model finds them in the image by name. */
static const struct {
    const char *name;
    op_fn op;
    const char *what;
} OPS[] = {
    {"op_framer", op_framer, "decode one Command frame: framer, its wire bytes in one buffer (COBS-decoded as they arrive)"},
    {"op_decode", op_decode, "decode one Command frame: ca_decode (CRC, fields)"},
    {"op_device", op_device, "state machine: ca_device_on_message (builds the Telemetry)"},
    {"op_encode", op_encode, "encode one Telemetry frame: ca_encode_frame"},
};
#define N_OPS (sizeof OPS / sizeof OPS[0])

/* The operations did their work: the framer ran `frames` times, the
 * device took all REPS Commands. */
static int results_ok(uint32_t frames)
{
    uint32_t cmd_len = (uint32_t)ca_message_len(CA_MSG_COMMAND);
    uint16_t last_seq = commands[REPS - 1u].seq;
    ca_msg check;
    int ok = 1;
    ok &= framer.out_len == cmd_len && framer.frames == frames;
    ok &= decode_result == CA_OK && decoded.type == CA_MSG_COMMAND &&
          memcmp(decoded.body.command.duty, DUTY, sizeof DUTY) == 0;
    ok &= dev.state == CA_ARMED && replies.count == 1 &&
          replies.msg[0].type == CA_MSG_TELEMETRY &&
          replies.msg[0].body.telemetry.ack_seq == last_seq &&
          memcmp(dev.outputs, DUTY, sizeof DUTY) == 0;
    ok &= tx_len > 0 && ca_decode_frame(tx, tx_len, &check) == CA_OK &&
          check.type == CA_MSG_TELEMETRY && check.body.telemetry.ack_seq == last_seq &&
          memcmp(check.body.telemetry.adc, ADC, sizeof ADC) == 0;
    return ok;
}

int main(int argc, char **argv)
{
    uint32_t base, calib, counts[N_OPS], total = 0, i;
    int trace = argc > 1 && strcmp(argv[1], "trace") == 0;

    SYST_RVR = SYST_MASK;
    SYST_CVR = 0;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_CLKSOURCE_CPU;

    /* Inputs: the wire frame of a Command, REPS Commands in sequence. */
    {
        ca_msg m = command(2);
        cmd_wire_len = ca_encode_frame(&m, cmd_wire, sizeof cmd_wire);
    }
    for (i = 0; i < REPS; i++) {
        commands[i] = command((uint16_t)(2u + i));
    }
    ca_framer_init(&framer);
    if (!arm_device() || cmd_wire_len == 0) {
        printf("cycles: setup failed\n");
        return 1;
    }

    if (trace) {
        /* The state the counting run ends in: the device has taken all REPS
         * Commands (the model uses the last call of each operation), and the
         * Telemetry encoded is the reply to the last. */
        for (i = 0; i < N_OPS; i++) {
            uint32_t k, calls = OPS[i].op == op_device ? REPS : 1u;
            for (k = 0; k < calls; k++) {
                OPS[i].op(k);
            }
        }
        if (!results_ok(1)) {
            printf("cycles: an operation gave a wrong result\n");
            return 1;
        }
        printf("cycles: traced one call of each of the %lu operations\n", (unsigned long)N_OPS);
        return 0;
    }

    base = ticks(op_nothing, REPS);
    calib = ticks(op_calibrate, REPS);
    if (calib <= base) {
        printf("cycles: SysTick does not advance (is QEMU run with -icount?)\n");
        return 1;
    }
    for (i = 0; i < N_OPS; i++) {
        counts[i] = instructions(OPS[i].op, base, calib);
        total += counts[i];
    }
    if (!results_ok(REPS)) {
        printf("cycles: an operation gave a wrong result\n");
        return 1;
    }

    printf("Cortex-M3 instruction counts (QEMU -icount shift=0; %lu instructions per SysTick "
           "tick, calibrated; %lu wire bytes in the Command frame)\n",
           (unsigned long)(((uint64_t)(CALIB_INSNS - 1u) * REPS + (calib - base) / 2u) /
                           (calib - base)),
           (unsigned long)cmd_wire_len);
    for (i = 0; i < N_OPS; i++) {
        printf("  %s %lu  %s\n", OPS[i].name, (unsigned long)counts[i], OPS[i].what);
    }
    printf("  total %lu  protocol work per control cycle\n", (unsigned long)total);
    return 0;
}
