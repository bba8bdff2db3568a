/// @file
/// hosmo: command-line entry point (the verbs are in the hosmo_cli library).
#include "commands.hpp"

int main(int argc, char** argv) { return hosmo::cli::run_main(argc, argv); }
