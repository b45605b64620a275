// Compile-time test: every kernel header, the C interface and a generated model header, included
// together, pull in none of the hosted-only parts of the C++ library that an embedded toolchain need
// not ship or that cost flash (strings, streams, locales, <iterator>). The guard macros are
// libstdc++'s; guard_names_are_real.cpp proves each one is what its header defines.
#include "maif/kernel/bpc.hpp"
#include "maif/kernel/control_output.hpp"
#include "maif/kernel/decoder.hpp"
#include "maif/kernel/decoder_layers.hpp"
#include "maif/kernel/encoder.hpp"
#include "maif/kernel/fixed_point.hpp"
#include "maif/kernel/int16_rows.hpp"
#include "maif/kernel/joint_limits.hpp"
#include "maif/kernel/joint_types.hpp"
#include "maif/kernel/kernel.hpp"
#include "maif/kernel/layer_desc.hpp"
#include "maif/kernel/maif.hpp"
#include "maif/kernel/maif_fixed.hpp"
#include "maif/kernel/maif_parameters.hpp"
#include "maif/kernel/maif_state.hpp"
#include "maif/kernel/model.hpp"
#include "maif/kernel/paif.hpp"
#include "maif/kernel/q_formats.hpp"
#include "maif/kernel/quantized_decoder.hpp"
#include "maif/kernel/quantized_layers.hpp"
#include "maif/kernel/quantized_sliced_decoder.hpp"
#include "maif/kernel/scalar_formats.hpp"
#include "maif/kernel/sliced_decoder.hpp"
#include "maif/kernel/torque_safety.hpp"
#include "maif/maif.h"
#include "maif/model/fixture32.hpp"

#if defined(__GLIBCXX__)
#if defined(_GLIBCXX_STRING)
#error "a kernel header includes <string>"
#endif
#if defined(_GLIBCXX_ITERATOR)
#error "a kernel header includes <iterator>"
#endif
#if defined(_GLIBCXX_IOSTREAM) || defined(_GLIBCXX_OSTREAM) || defined(_GLIBCXX_ISTREAM) || defined(_GLIBCXX_SSTREAM)
#error "a kernel header includes a stream header"
#endif
#if defined(_GLIBCXX_LOCALE) || defined(_LOCALE_CLASSES_H)
#error "a kernel header includes locale support"
#endif
#endif

// Instantiated, so that the templates' bodies are compiled too.
template class maif::kernel::Maif<float, maif::model::fixture32>;
template class maif::kernel::Paif<maif::kernel::Q15_16, 7>;
template class maif::kernel::Bpc<maif::kernel::Q15_16, 7>;
