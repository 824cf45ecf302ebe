// Compiled by arch.build_rooms with the io room's include roots only: io does not link fit
// (host/rooms.txt), so fit's header is not there and this must not compile.
#include "fit/fit.hpp"

int main() { return 0; }
