// The include guards freestanding_headers.cpp tests for are the ones libstdc++ defines.
#include <iostream>
#include <iterator>
#include <locale>
#include <sstream>
#include <string>

#if defined(__GLIBCXX__)
#if !defined(_GLIBCXX_STRING) || !defined(_GLIBCXX_ITERATOR) || !defined(_GLIBCXX_IOSTREAM) || \
    !defined(_GLIBCXX_OSTREAM) || !defined(_GLIBCXX_ISTREAM) || !defined(_GLIBCXX_SSTREAM) ||   \
    !defined(_GLIBCXX_LOCALE) || !defined(_LOCALE_CLASSES_H)
#error "a libstdc++ include guard has another name: update freestanding_headers.cpp"
#endif
#endif
