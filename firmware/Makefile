# Builds and tests of the firmware's protocol code: on the host, and for the
# Due's Cortex-M3 (SAM3X8E) with the arm-none-eabi toolchain and QEMU.
#   make -C firmware test         host build with -Wall -Wextra -Werror -std=c99, run
#   make -C firmware test-m3      all of the Cortex-M3 targets below:
#     run-m3           the host tests built for the Cortex-M3, run under QEMU
#                      (twice: traps armed, and the Due image's objects),
#                      each must print the host run's summary line
#     test-m3-trap     the unaligned-load and divide-by-zero traps fire
#     size-check       the sketch's Due image: flash, RAM, stack vs budgets
#     test-size-check  size-check fails when over each budget
#     cycles-check     instruction counts and the cycle estimate of the
#                      protocol work per cycle, against its budget
#                      (cycles-m3 is the same)
#     test-cycles-check  cycles-check fails when over its budget
#   make -C firmware clean
# SANITIZE=0 turns off AddressSanitizer/UBSan (on by default where gcc has
# them; they catch any out-of-bounds access the tests provoke).
# The Cortex-M3 targets need the Debian packages gcc-arm-none-eabi,
# libnewlib-arm-none-eabi and qemu-system-arm.

CC ?= cc
SANITIZE ?= 1
CFLAGS_BASE = -std=c99 -Wall -Wextra -Werror -pedantic -Wshadow -Wconversion -O1 -g
ifeq ($(SANITIZE),1)
SAN = -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
endif
CFLAGS ?= $(CFLAGS_BASE) $(SAN)

BUILD = build
SRC = cooparm_due/protocol.c cooparm_due/device.c test/test_protocol.c
HDR = cooparm_due/protocol.h cooparm_due/device.h
VECTORS = test_vectors/vectors.txt

.PHONY: test clean test-m3 run-m3 test-m3-trap size-check test-size-check cycles-m3 \
	cycles-check test-cycles-check

test: $(BUILD)/test_protocol
	./$(BUILD)/test_protocol $(VECTORS)

$(BUILD)/test_protocol: $(SRC) $(HDR)
	mkdir -p $(BUILD)
	$(CC) $(CFLAGS) -o $@ $(SRC)

clean:
	rm -rf $(BUILD)

# ---- Cortex-M3 -------------------------------------------------------------

M3_PREFIX = arm-none-eabi-
M3_CC = $(M3_PREFIX)gcc
M3_CXX = $(M3_PREFIX)g++
M3_SIZE = $(M3_PREFIX)size
QEMU = qemu-system-arm
PYTHON = python3
COMMA = ,

# The Due's core: Cortex-M3, Thumb-2, no FPU (soft float), newlib nano.
M3_ARCH = -mcpu=cortex-m3 -mthumb -mfloat-abi=soft
M3_WARN = -Wall -Wextra -Werror -Wshadow -Wconversion -Wcast-align=strict -Wdouble-promotion
M3_OPT = -Os -g -ffunction-sections -fdata-sections
M3_STD_C = -std=c99 -pedantic
# startup code and the board support need GNU C (asm, attributes)
M3_STD_GNU = -std=gnu99

# -- the sketch as a Due image: SAM3X8E memory map, Arduino shim ----------
# Built like the Arduino SAM core builds a sketch (-Os, sections, unaligned
# loads allowed as the M3 does them in hardware, C++ for the .ino with
# Arduino.h included first), against due/Arduino.h.
DUE = $(BUILD)/due
DUE_CFLAGS = $(M3_ARCH) $(M3_WARN) $(M3_OPT) -fstack-usage -fcallgraph-info=su
DUE_CXXFLAGS = -std=gnu++11 -fno-rtti -fno-exceptions -fno-threadsafe-statics
# The SAM3X8E has 45 peripheral interrupts; the SAM core arms no traps.
DUE_STARTUP_FLAGS = -DM3_IRQS=45 -DM3_TRAPS=0
DUE_PROTO = $(DUE)/cooparm_due/protocol.o $(DUE)/cooparm_due/device.o
DUE_OBJ = $(DUE_PROTO) $(DUE)/cooparm_due/cooparm_due.o $(DUE)/due/arduino_shim.o \
	$(DUE)/m3/startup.o
DUE_LDFLAGS = $(M3_ARCH) -nostartfiles --specs=nano.specs -Lm3 -Tdue/sam3x8e.ld -Wl,--gc-sections

# Budgets, with the margin stated: half of the Due's 512 KB of flash and
# half of its 96 KB of SRAM, the other halves left to the Arduino SAM core
# that the shim stands in for (USB stack, clock and pin setup, its startup)
# and to growth. RAM counts .data + .bss + STACK_BUDGET; the worst call path
# from main() must fit in STACK_BUDGET, which leaves the rest of it to the
# core's interrupt handlers and USB calls.
FLASH_BUDGET ?= 262144
RAM_BUDGET ?= 49152
STACK_BUDGET ?= 8192

$(DUE)/cooparm_due/%.o: cooparm_due/%.c $(HDR)
	@mkdir -p $(@D)
	$(M3_CC) $(M3_STD_C) $(DUE_CFLAGS) -c $< -o $@
$(DUE)/cooparm_due/cooparm_due.o: cooparm_due/cooparm_due.ino $(HDR) due/Arduino.h
	@mkdir -p $(@D)
	$(M3_CXX) $(DUE_CXXFLAGS) $(DUE_CFLAGS) -Icooparm_due -include due/Arduino.h -x c++ -c $< -o $@
$(DUE)/due/arduino_shim.o: due/arduino_shim.cpp due/Arduino.h m3/m3.h
	@mkdir -p $(@D)
	$(M3_CXX) $(DUE_CXXFLAGS) $(DUE_CFLAGS) -c $< -o $@
$(DUE)/m3/startup.o: m3/startup.c m3/m3.h
	@mkdir -p $(@D)
	$(M3_CC) $(M3_STD_GNU) $(DUE_CFLAGS) $(DUE_STARTUP_FLAGS) -c $< -o $@

$(DUE)/cooparm_due.elf: $(DUE_OBJ) due/sam3x8e.ld m3/sections.ld
	$(M3_CC) $(DUE_LDFLAGS) -Wl,-Map=$(DUE)/cooparm_due.map -o $@ $(DUE_OBJ)

size-check: $(DUE)/cooparm_due.elf due/size_check.py
	$(M3_SIZE) $<
	$(PYTHON) due/size_check.py --elf $< --map $(DUE)/cooparm_due.map --size $(M3_SIZE) \
	  --objdump $(M3_PREFIX)objdump --cxxfilt $(M3_PREFIX)c++filt \
	  --root main --flash-budget $(FLASH_BUDGET) --ram-budget $(RAM_BUDGET) \
	  --stack-budget $(STACK_BUDGET) $(patsubst %.o,%.ci,$(DUE_OBJ))

# The check must be able to fail: a budget below the real figure, one at a
# time, must make size-check exit non-zero and say which is over.
test-size-check: $(DUE)/cooparm_due.elf
	@for b in FLASH_BUDGET RAM_BUDGET STACK_BUDGET; do \
	  if $(MAKE) --no-print-directory -s size-check $$b=100 > $(DUE)/budget_$$b.log 2>&1; then \
	    cat $(DUE)/budget_$$b.log; echo "FAIL: size-check passed with $$b=100"; exit 1; fi; \
	  if ! grep -q "over budget" $(DUE)/budget_$$b.log; then \
	    cat $(DUE)/budget_$$b.log; echo "FAIL: size-check with $$b=100 failed without saying so"; exit 1; fi; \
	  echo "size-check fails as it should with $$b=100: $$(grep 'over budget' $(DUE)/budget_$$b.log)"; \
	done

# -- images for QEMU's mps2-an385 (a Cortex-M3), with semihosting ---------
# The test build of the project's code uses -mno-unaligned-access, so that
# the compiler never relies on the M3's unaligned loads itself; with
# CCR.UNALIGN_TRP armed, any unaligned access left is the code's own.
M3Q = $(BUILD)/m3
M3Q_CFLAGS = $(M3_ARCH) $(M3_WARN) $(M3_OPT) -mno-unaligned-access
# C library functions the code calls, run with the unaligned trap
# suspended (m3/libc_untrapped.c says why).
M3_LIBC_WRAP = memcpy memmove memset memcmp strlen strcmp strpbrk strtok fopen fclose \
	fflush fgets fputc fputs puts putchar fwrite printf fprintf snprintf
M3Q_LDFLAGS = $(M3_ARCH) -nostartfiles --specs=nano.specs --specs=rdimon.specs \
	-Lm3 -Tm3/mps2-an385.ld -Wl,--gc-sections $(addprefix -Wl$(COMMA)--wrap=,$(M3_LIBC_WRAP))
M3Q_SEMI = $(M3Q)/m3/semihost.o $(M3Q)/m3/libc_untrapped.o
M3Q_BOARD = $(M3Q)/m3/startup.o $(M3Q_SEMI)
# Images of the Due's own objects (unaligned loads allowed) arm only the
# divide-by-zero trap.
M3Q_BOARD_DIV0 = $(M3Q)/m3/startup_div0.o $(M3Q_SEMI)
M3Q_PROTO = $(M3Q)/cooparm_due/protocol.o $(M3Q)/cooparm_due/device.o
M3_LD = m3/mps2-an385.ld m3/sections.ld
QEMU_RUN = timeout 600 $(QEMU) -M mps2-an385 -nographic -monitor none -serial none
QEMU_SEMI = -semihosting-config enable=on,target=native

# The million-trial corruption test of the host run would take most of the
# QEMU runs' time; on the M3 it runs 100000 trials (the host run keeps the
# million, which is the one that makes a weakened CRC fail).
M3_CORRUPTION_TRIALS = 100000
$(M3Q)/test/test_protocol.o: M3Q_CFLAGS += -DCA_TEST_CORRUPTION_TRIALS=$(M3_CORRUPTION_TRIALS)
$(M3Q)/cooparm_due/%.o $(M3Q)/test/%.o: M3_STD = $(M3_STD_C)
$(M3Q)/m3/%.o: M3_STD = $(M3_STD_GNU)
$(M3Q)/%.o: %.c $(HDR) m3/m3.h
	@mkdir -p $(@D)
	$(M3_CC) $(M3_STD) $(M3Q_CFLAGS) -c $< -o $@
$(M3Q)/m3/startup_div0.o: m3/startup.c m3/m3.h
	@mkdir -p $(@D)
	$(M3_CC) $(M3_STD_GNU) $(M3Q_CFLAGS) -DM3_TRAPS=M3_CCR_DIV_0_TRP -c $< -o $@

$(M3Q)/test_protocol.elf: $(M3Q)/test/test_protocol.o $(M3Q_PROTO) $(M3Q_BOARD) $(M3_LD)
	$(M3_CC) $(M3Q_LDFLAGS) -o $@ $(filter %.o,$^)
$(M3Q)/test_protocol_due.elf: $(M3Q)/test/test_protocol.o $(DUE_PROTO) $(M3Q_BOARD_DIV0) $(M3_LD)
	$(M3_CC) $(M3Q_LDFLAGS) -o $@ $(filter %.o,$^)
$(M3Q)/trap_test.elf: $(M3Q)/m3/trap_test.o $(M3Q_BOARD) $(M3_LD)
	$(M3_CC) $(M3Q_LDFLAGS) -o $@ $(filter %.o,$^)
# The instruction counts are of the code as the Due runs it: its objects,
# and the C library without the wrappers (this image arms no unaligned trap).
M3Q_CYCLES_LDFLAGS = $(M3_ARCH) -nostartfiles --specs=nano.specs --specs=rdimon.specs \
	-Lm3 -Tm3/mps2-an385.ld -Wl,--gc-sections
$(M3Q)/cycles.elf: $(M3Q)/m3/cycles.o $(DUE_PROTO) $(M3Q)/m3/startup_div0.o $(M3Q)/m3/semihost.o \
	$(M3_LD)
	$(M3_CC) $(M3Q_CYCLES_LDFLAGS) -o $@ $(filter %.o,$^)

# The host suite on the emulated M3: same checks, same vectors (read by
# semihosting), the exit status from SYS_EXIT. First the test build with
# both traps armed, then the Due image's protocol.o and device.o.
run-m3: $(M3Q)/test_protocol.elf $(M3Q)/test_protocol_due.elf
	@for elf in $^; do \
	  echo "== $$elf"; log=$${elf%.elf}.log; \
	  $(QEMU_RUN) $(QEMU_SEMI),arg=test_protocol,arg=$(VECTORS) -kernel $$elf > $$log 2>&1; \
	  status=$$?; cat $$log; [ $$status -eq 0 ] || exit $$status; \
	done

# Each trap must fire: a run that ends in anything but the named UsageFault
# (a normal exit included) fails this target.
test-m3-trap: $(M3Q)/trap_test.elf
	@for t in unaligned:UNALIGNED div0:DIVBYZERO; do \
	  name=$${t%%:*}; fault=$${t#*:}; log=$(M3Q)/trap_$$name.log; \
	  if $(QEMU_RUN) $(QEMU_SEMI),arg=trap_test,arg=$$name -kernel $< > $$log 2>&1; then \
	    cat $$log; echo "FAIL: the $$name test ran to completion: trap not armed"; exit 1; fi; \
	  if ! grep -q "UsageFault: .*$$fault" $$log; then \
	    cat $$log; echo "FAIL: the $$name test did not end in a $$fault UsageFault"; exit 1; fi; \
	  echo "trap armed: $$name -> $$(grep "UsageFault" $$log)"; \
	done

# Cycle cost of the protocol work of one control cycle (m3/cycle_model.py
# says how): instruction counts with QEMU's virtual clock tied to
# instructions, then one call of each operation traced instruction by
# instruction (PC and registers before each), turned into cycles on the
# Due: the SAM3X8E at 84 MHz with 4 flash wait states (EEFC_FMR.FWS = 4,
# as the Arduino SAM core sets it for 84 MHz), for the 1 kHz control
# period. The check fails when the realistic estimate exceeds
# CYCLE_BUDGET_PERCENT of the period, the target of 5 % (firmware/README.md
# has the figures).
CPU_MHZ = 84
FLASH_WAIT_STATES = 4
CONTROL_PERIOD_US = 1000
CYCLE_BUDGET_PERCENT ?= 5

$(M3Q)/cycles.log: $(M3Q)/cycles.elf
	$(QEMU_RUN) -icount shift=0 $(QEMU_SEMI),arg=cycles -kernel $< > $@ 2>&1 || { cat $@; rm -f $@; exit 1; }
$(M3Q)/cycles_trace.log: $(M3Q)/cycles.elf
	rm -f $@
	$(QEMU_RUN) -singlestep -d exec,cpu,nochain -D $@ $(QEMU_SEMI),arg=cycles,arg=trace \
	  -kernel $< > $(M3Q)/cycles_trace.out 2>&1 || { cat $(M3Q)/cycles_trace.out; rm -f $@; exit 1; }

cycles-check: $(M3Q)/cycles.log $(M3Q)/cycles_trace.log m3/cycle_model.py
	@cat $(M3Q)/cycles.log
	$(PYTHON) m3/cycle_model.py --counts $(M3Q)/cycles.log --trace $(M3Q)/cycles_trace.log \
	  --elf $(M3Q)/cycles.elf --objdump $(M3_PREFIX)objdump --cpu-mhz $(CPU_MHZ) \
	  --fws $(FLASH_WAIT_STATES) --period-us $(CONTROL_PERIOD_US) \
	  --budget-percent $(CYCLE_BUDGET_PERCENT)
cycles-m3: cycles-check

# The check must be able to fail: a budget below the estimate must make
# cycles-check exit non-zero and say so.
test-cycles-check: $(M3Q)/cycles.log $(M3Q)/cycles_trace.log
	@if $(MAKE) --no-print-directory -s cycles-check CYCLE_BUDGET_PERCENT=1 > $(M3Q)/cycles_budget.log 2>&1; then \
	  cat $(M3Q)/cycles_budget.log; echo "FAIL: cycles-check passed with CYCLE_BUDGET_PERCENT=1"; exit 1; fi; \
	if ! grep -q "over budget" $(M3Q)/cycles_budget.log; then \
	  cat $(M3Q)/cycles_budget.log; echo "FAIL: cycles-check with CYCLE_BUDGET_PERCENT=1 failed without saying so"; exit 1; fi; \
	echo "cycles-check fails as it should with CYCLE_BUDGET_PERCENT=1: $$(grep 'over budget' $(M3Q)/cycles_budget.log)"

# Everything on the Cortex-M3; both emulated runs must end in the host
# run's summary line, exactly.
test-m3: $(BUILD)/test_protocol run-m3 test-m3-trap size-check test-size-check cycles-check \
	test-cycles-check
	@host=$$(./$(BUILD)/test_protocol $(VECTORS) 2>&1 | tail -n 1); \
	for log in $(M3Q)/test_protocol.log $(M3Q)/test_protocol_due.log; do \
	  m3=$$(tail -n 1 $$log); \
	  if [ "$$host" != "$$m3" ]; then echo "FAIL: host '$$host', $$log '$$m3'"; exit 1; fi; \
	done; \
	echo "Cortex-M3 under QEMU, both builds: $$host (as on the host)"
