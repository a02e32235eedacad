#pragma once

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

namespace ratvision::apps {

/// The user's standard error. main() moves what libraries print (libjpeg and
/// libpng warnings, OpenCV, FFmpeg, GStreamer) off file descriptor 2, so that
/// every failure is exactly one line of ours; this stream still reaches the
/// user. With RATVISION_LIBRARY_STDERR=1 library output is kept (debugging).
std::FILE* userErr();
void silenceLibraryOutput();

/// Validators for numeric flags, checked on the text before conversion, so
/// that `-1` or `18446744073709551616` never wraps into a huge unsigned.
CLI::Validator integerIn(long long lo, long long hi);
/// An unsigned 64-bit integer written as plain digits (no sign, no space):
/// `--seed`, whose range is all of uint64_t.
CLI::Validator unsignedInteger64();
/// A finite number in (0, hi].
CLI::Validator positiveNumber(double hi);
/// A heading tolerance in degrees: [0, 180], or -1 for "ignore headings".
CLI::Validator headingDegrees();

}  // namespace ratvision::apps
