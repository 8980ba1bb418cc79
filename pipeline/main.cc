#include "pipeline/cli.h"

int main(int argc, char** argv) { return sgcal::RunCli(argc, argv); }
