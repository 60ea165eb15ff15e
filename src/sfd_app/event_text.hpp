#pragma once
// Numbers as text without printf, first for the live monitor's event lines: an
// alarm line is on the path from a row's arrival to the event a broker passes
// on, and printf's %g code and tables are cold after a millisecond's sleep
// (12-15 µs of a 75 µs latency, measured). append_12g does it with a few dozen
// instructions of integer arithmetic instead.
#include <cstdint>
#include <string>

namespace sfd::app {

/// The decimal digits of n.
void append_integer(std::string& out, std::uint64_t n);

/// `v` to 12 significant digits, exactly as printf's "%.12g" prints it
/// (rounded from the exact binary value, ties to even); "null" if not finite.
void append_12g(std::string& out, double v);

/// `v` as the shortest text that reads back to it; "null" if not finite.
void append_shortest(std::string& out, double v);

}  // namespace sfd::app
