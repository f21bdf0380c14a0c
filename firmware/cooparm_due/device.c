/*
 * cooparm Due link: device state machine. See device.h, docs/protocol.md.
 */
#include "device.h"

#include <string.h>

CA_OPTIMIZE_FOR_SPEED

void ca_device_default_config(ca_device_config *cfg)
{
    cfg->fw_major = CA_FW_MAJOR;
    cfg->fw_minor = CA_FW_MINOR;
    cfg->fw_patch = CA_FW_PATCH;
    cfg->adc_bits = 12;
    cfg->pwm_bits = 12;
    cfg->watchdog_ms = 50;
    cfg->max_command_rate_hz = 1000;
}

void ca_device_init(ca_device *d, const ca_device_config *cfg)
{
    memset(d, 0, sizeof *d);
    if (cfg != NULL) {
        d->cfg = *cfg;
    } else {
        ca_device_default_config(&d->cfg);
    }
    d->state = CA_DISCONNECTED;
    d->fault = CA_FAULT_NONE;
}

/* The next reply, its header filled in; the caller sets every field of the
 * body member of its type. */
static ca_msg *push(ca_device *d, ca_replies *r, uint32_t now_us, uint8_t type)
{
    ca_msg *m;
    if (r->count >= 2u) {
        return NULL;
    }
    m = &r->msg[r->count++];
    m->version = CA_PROTO_VERSION;
    m->type = type;
    m->seq = d->tx_seq++;
    m->timestamp_us = now_us;
    return m;
}

static void zero_outputs(ca_device *d)
{
    memset(d->outputs, 0, sizeof d->outputs);
}

static void latch(ca_device *d, uint32_t now_us, uint8_t code, uint32_t detail,
                  ca_replies *r)
{
    ca_msg *m;
    zero_outputs(d);
    d->state = CA_DISCONNECTED;
    d->have_expected_seq = false;
    d->fault = code;
    m = push(d, r, now_us, CA_MSG_FAULT);
    if (m != NULL) {
        m->body.fault.code = code;
        m->body.fault.detail = detail;
    }
}

static void tick(ca_device *d, uint32_t now_us, ca_replies *r)
{
    if (d->state == CA_ARMED) {
        uint32_t elapsed = now_us - d->last_cmd_us; /* wraps correctly */
        if (elapsed >= (uint32_t)d->cfg.watchdog_ms * 1000u) {
            latch(d, now_us, CA_FAULT_LINK_WATCHDOG, elapsed, r);
        }
    }
}

uint16_t ca_device_status(const ca_device *d)
{
    uint16_t s = 0;
    if (d->state == CA_ARMED) {
        s |= CA_STATUS_ARMED;
    }
    if (d->state != CA_DISCONNECTED) {
        s |= CA_STATUS_HANDSHAKEN;
    }
    if (d->fault != CA_FAULT_NONE) {
        s |= CA_STATUS_FAULT_LATCHED;
    }
    if (d->fault == CA_FAULT_LINK_WATCHDOG) {
        s |= CA_STATUS_WATCHDOG_TRIPPED;
    }
    return s;
}

void ca_device_tick(ca_device *d, uint32_t now_us, ca_replies *r)
{
    r->count = 0;
    tick(d, now_us, r);
}

void ca_device_raise_fault(ca_device *d, uint32_t now_us, uint8_t code,
                           uint32_t detail, ca_replies *r)
{
    r->count = 0;
    tick(d, now_us, r);
    if (code != CA_FAULT_NONE) {
        latch(d, now_us, code, detail, r);
    }
}

void ca_device_on_frame_error(ca_device *d, uint32_t now_us, ca_replies *r)
{
    r->count = 0;
    d->counters.framing_errors++;
    tick(d, now_us, r);
}

static void telemetry(ca_device *d, uint32_t now_us, uint16_t ack_seq, bool rejected,
                      const uint16_t adc[CA_JOINTS], ca_replies *r)
{
    ca_msg *m = push(d, r, now_us, CA_MSG_TELEMETRY);
    ca_telemetry *t;
    if (m == NULL) {
        return;
    }
    t = &m->body.telemetry;
    t->ack_seq = ack_seq;
    t->status = (uint16_t)(ca_device_status(d) | (rejected ? CA_STATUS_REJECTED : 0u));
    t->fault_code = d->fault;
    memcpy(t->adc, adc, sizeof t->adc);
    memcpy(t->applied, d->outputs, sizeof t->applied);
    t->counters = d->counters;
}

void ca_device_on_message(ca_device *d, uint32_t now_us, const ca_msg *m,
                          const uint16_t adc[CA_JOINTS], ca_replies *r)
{
    bool rejected = false;
    int j;
    r->count = 0;
    tick(d, now_us, r);

    if (m->type == CA_MSG_HELLO) {
        ca_msg *a;
        uint8_t result;
        zero_outputs(d);
        if (CA_VERSION_MAJOR(m->version) == CA_PROTO_MAJOR) {
            d->state = CA_HANDSHAKEN;
            d->have_expected_seq = true;
            d->expected_seq = (uint16_t)(m->seq + 1u);
            result = CA_HELLO_ACCEPTED;
        } else {
            d->state = CA_DISCONNECTED;
            d->have_expected_seq = false;
            result = CA_HELLO_REFUSED_VERSION;
        }
        a = push(d, r, now_us, CA_MSG_HELLO_ACK);
        if (a != NULL) {
            ca_hello_ack *h = &a->body.hello_ack;
            h->result = result;
            h->fw_major = d->cfg.fw_major;
            h->fw_minor = d->cfg.fw_minor;
            h->fw_patch = d->cfg.fw_patch;
            h->joint_count = CA_JOINTS;
            h->adc_bits = d->cfg.adc_bits;
            h->pwm_bits = d->cfg.pwm_bits;
            h->watchdog_ms = d->cfg.watchdog_ms;
            h->max_command_rate_hz = d->cfg.max_command_rate_hz;
            h->host_id = m->body.hello.host_id;
        }
        return;
    }

    if ((m->type != CA_MSG_ARM && m->type != CA_MSG_DISARM && m->type != CA_MSG_COMMAND &&
         m->type != CA_MSG_PING) ||
        CA_VERSION_MAJOR(m->version) != CA_PROTO_MAJOR) {
        d->counters.other_errors++;
        return;
    }

    if (d->have_expected_seq) {
        uint16_t gap = (uint16_t)(m->seq - d->expected_seq);
        if (gap >= 0x8000u) {
            d->counters.seq_gaps++; /* stale or duplicate: ignored */
            return;
        }
        d->counters.seq_gaps += gap;
        d->expected_seq = (uint16_t)(m->seq + 1u);
    }

    switch (m->type) {
    case CA_MSG_ARM:
        if (d->state == CA_HANDSHAKEN) {
            d->state = CA_ARMED;
            d->fault = CA_FAULT_NONE;
            zero_outputs(d);
            d->last_cmd_us = now_us;
        } else if (d->state == CA_DISCONNECTED) {
            rejected = true;
        }
        break;
    case CA_MSG_DISARM:
        if (d->state == CA_ARMED) {
            d->state = CA_HANDSHAKEN;
        }
        zero_outputs(d);
        break;
    case CA_MSG_COMMAND:
        if (d->state == CA_ARMED) {
            for (j = 0; j < CA_JOINTS; j++) {
                int16_t v = m->body.command.duty[j];
                d->outputs[j] = v < -32767 ? (int16_t)-32767 : v;
            }
            d->last_cmd_us = now_us;
        } else {
            rejected = true;
        }
        break;
    default: { /* Ping */
        ca_msg *p = push(d, r, now_us, CA_MSG_PONG);
        if (p != NULL) {
            p->body.ping.nonce = m->body.ping.nonce;
        }
        return;
    }
    }
    telemetry(d, now_us, m->seq, rejected, adc, r);
}

void ca_device_on_frame(ca_device *d, uint32_t now_us, const uint8_t *bytes,
                        size_t len, const uint16_t adc[CA_JOINTS], ca_replies *r)
{
    ca_msg m;
    ca_err e = ca_decode(bytes, len, &m);
    if (e == CA_OK) {
        ca_device_on_message(d, now_us, &m, adc, r);
        return;
    }
    switch (e) {
    case CA_ERR_BAD_CRC:
        d->counters.crc_errors++;
        break;
    case CA_ERR_TOO_SHORT:
    case CA_ERR_BAD_LENGTH:
        d->counters.length_errors++;
        break;
    case CA_ERR_COBS:
    case CA_ERR_OVERSIZE:
        d->counters.framing_errors++;
        break;
    default:
        d->counters.other_errors++;
        break;
    }
    r->count = 0;
    tick(d, now_us, r);
}

void ca_duty_to_pwm(int16_t duty, uint8_t bits, uint16_t *count, bool *reverse)
{
    uint32_t b = bits < 1u ? 1u : (bits > 16u ? 16u : bits);
    uint32_t max = (1u << b) - 1u;
    uint32_t mag = duty < 0 ? (uint32_t)(-(int32_t)duty) : (uint32_t)duty;
    if (mag > 32767u) {
        mag = 32767u;
    }
    *count = (uint16_t)((mag * max + 16383u) / 32767u);
    *reverse = duty < 0;
}
