#include "app/commands.hpp"

int main(int argc, char** argv) { return runout::app::main_cli(argc, argv); }
