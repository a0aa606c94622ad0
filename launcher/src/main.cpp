// wurster: one command for a whole run. See `wurster --help`.
#include "wurster/launcher/launcher.hpp"

int main(int argc, char** argv) { return wurster::launcher::main_entry(argc, argv); }
