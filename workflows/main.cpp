// arbormesh command line (workflows/cli.h): parses arguments into the stage config structs
// and calls the stage functions (workflows/stages.h). Exit status: 0 ok, 2 bad usage/input,
// 3 stage failure.
#include "workflows/cli.h"

int main(int argc, char** argv) {
  arbor::CliRequest request;
  const int status = arbor::parse_command_line(argc, argv, request);
  if (status >= 0) return status;
  return arbor::run_command_line(request);
}
