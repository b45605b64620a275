#!/usr/bin/env bash
# Flash and RAM of one generated model's MAIF on the Cortex-M7 (arm-none-eabi, the M7 toolchain's
# flags), per decoder path: the model's weights source and the C interface's kernel code for it
# (kernel/c_abi/maif_c_model.cpp) are cross-compiled, the arrays each path reads summed from the
# object's symbols (arm-none-eabi-nm -S), and the RAM of Maif + MaifState + MaifWorkspace taken from a
# probe object (sizeof, compiled for the M7). A measurement, not a test.
#   tests/m7/footprint.sh GENERATED_DIR NAME      e.g. build-dev/generated/mvae128 mvae128
set -euo pipefail
gen=$1 name=$2
src=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags="-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb -ffunction-sections -fdata-sections -fno-exceptions
       -fno-rtti -O3 -DNDEBUG -ffp-contract=off -std=c++20 -I$src/kernel/include -I$src/kernel/c_abi -I$gen"
arm-none-eabi-g++ $flags -c "$gen/maif/model/$name.cpp" -o "$work/weights.o"
arm-none-eabi-g++ $flags -DMAIF_C_MODEL="$name" -DMAIF_C_MODEL_HEADER="\"maif/model/$name.hpp\"" \
  -c "$src/kernel/c_abi/maif_c_model.cpp" -o "$work/kernel.o"
cat > "$work/ram.cpp" <<CPP
#include "maif/kernel/maif.hpp"
#include "maif/model/$name.hpp"
using M = maif::model::$name;
using K = maif::kernel::Maif<float, M, maif::kernel::DecoderPath::fast>;
extern "C" char maif_ram_float[sizeof(K) + sizeof(K::State) + sizeof(K::Workspace)];
char maif_ram_float[sizeof(K) + sizeof(K::State) + sizeof(K::Workspace)];
CPP
if grep -q "qweight" "$gen/maif/model/$name.hpp"; then
  cat >> "$work/ram.cpp" <<CPP
#include "maif/kernel/maif_fixed.hpp"
using Q = maif::kernel::Maif<maif::kernel::Q15_16, M>;
extern "C" char maif_ram_q16[sizeof(Q) + sizeof(Q::State) + sizeof(Q::Workspace)];
char maif_ram_q16[sizeof(Q) + sizeof(Q::State) + sizeof(Q::Workspace)];
CPP
fi
arm-none-eabi-g++ $flags -c "$work/ram.cpp" -o "$work/ram.o"
arm-none-eabi-nm -S -C --radix=d "$work/weights.o" | awk -v name="$name" '
  NF >= 4 { size = ($2 + 0); sym = $4;
    enc = sym ~ /::enc_/;
    if (enc) { encoders += size; next }
    if (sym ~ /sigma_v_sqrt_u16$/) { roots += size; next }
    if (sym ~ /_q8::/ && sym ~ /::qweight$|::qbias$|::weight_shift$/) { q8 += size; next }
    if (sym ~ /::qweight$|::qbias$|::weight_shift$|::qforward|::qvjp/) { q += size; next }
    if (sym ~ /::forward_weights$|::vjp_weights$/) { packed += size; next }
    if (sym ~ /::row_weights$|::row_scale$/) { rows += size; next }
    if (sym ~ /::weight$|::bias$/) { if (sym ~ /dec_v_0::|dec_q_/ || sym ~ /::bias$/) fc += size; else convt += size; next }
    if (sym ~ /sigma_v/) { sigma += size; next }
    other += size }
  END {
    printf "%s weights (KB): FC weights+biases %.1f, conv-t PyTorch layout %.1f, conv-t packed %.1f, sigma_v tables %.1f, encoders %.1f, other %.1f\n",
      name, fc/1024, convt/1024, packed/1024, sigma/1024, encoders/1024, other/1024
    if (rows > 0)
      printf "%s FC int16 rows (KB, read by the fast path in place of those FC layers float weights): %.1f\n", name, rows/1024
    if (q + roots > 0)
      printf "%s integer path arrays (KB): int16 decoders %.1f + 16-bit pixel root table %.1f = %.1f\n", name, q/1024, roots/1024, (q + roots)/1024
    if (q8 > 0)
      printf "%s_q8 integer path arrays (KB): int8 decoders %.1f + 16-bit pixel root table %.1f = %.1f\n", name, q8/1024, roots/1024, (q8 + roots)/1024 }'
arm-none-eabi-size "$work/kernel.o" | awk -v name="$name" 'NR == 2 { printf "%s float MAIF kernel code (C interface, fast path + sliced + encoders): text %.1f KB, data %d B, bss %d B\n", name, $1/1024, $2, $3 }'
arm-none-eabi-nm -S --radix=d "$work/ram.o" | awk -v name="$name" '$4 ~ /maif_ram_/ { printf "%s RAM %s: %d B (%.1f KB)\n", name, substr($4, 10), ($2 + 0), ($2 + 0)/1024 }'
