// The `sightline` command line: the main job of the library on a built-in default or the user's
// data (run(), common.hpp). Exit codes: 0 success, 1 internal error, 2 bad input (nothing written).
#include "common.hpp"

int main(int argc, char** argv) { return sightline::cli::run(argc, argv); }
