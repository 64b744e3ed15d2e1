// `python3 -m sightline fly|replay|harris ...`: the C++ program's own commands (bindings/cli, the
// library sightline_cli_commands), run inside this interpreter, so that each command exists once.
// The program's hand-off to Python (figures, campaigns) is pointed at this interpreter and package.
#include <cstdio>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "common.hpp"

namespace py = pybind11;

namespace sightline::python {

void bind_cli(py::module_& m) {
  m.def(
      "_run_cli",
      [](std::vector<std::string> args, const std::string& package, const std::string& executable) {
        cli::set_python_hand_off({package, executable});
        std::vector<char*> argv;
        for (std::string& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        int status = 0;
        {
          py::gil_scoped_release release;
          status = cli::run(static_cast<int>(args.size()), argv.data());
          std::fflush(stdout);
          std::fflush(stderr);
        }
        return status;
      },
      py::arg("args"), py::arg("package"), py::arg("executable"),
      R"doc(_run_cli(args: list[str], package: str, executable: str) -> int

Runs the `sightline` program's command line (args[0] its name) in this process and returns its
exit code; figures and campaigns are handed to `executable -m sightline...` with `package` on
PYTHONPATH. The GIL is released while it runs. Use `python3 -m sightline`.)doc");
}

}  // namespace sightline::python
