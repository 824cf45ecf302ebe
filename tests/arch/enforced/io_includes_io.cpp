// Compiled by arch.build_rooms with the io room's include roots only: a header of the room
// itself is found (the control for io_includes_fit.cpp).
#include "io/error.hpp"

int main() { return 0; }
