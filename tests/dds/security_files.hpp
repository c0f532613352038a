// DDS Security files for the secured deployment tests (docs/security.md): made by
// `scripts/osprey-dev certs` in the test's temp dir (short validity), and openssl smime to re-sign
// a document a test has changed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "../support/cli.hpp"

namespace osprey::test {

/// `scripts/osprey-dev certs GRAPH DIR --days 1 EXTRA` with `env` ("NAME=value", the graph's
/// substitutions) set, using the built CLI.
inline CommandResult make_security_files(const std::string& graph, const std::filesystem::path& dir,
                                         const std::vector<std::string>& env, const std::string& extra = "") {
  std::string cmd = "env OSPREY_CLI=" + std::string(OSPREY_CLI);
  for (const std::string& e : env) cmd += " '" + e + "'";
  cmd +=
      " " + source_path("scripts/osprey-dev").string() + " certs " + graph + " " + dir.string() + " --days 1 " + extra;
  return run_shell(cmd);
}

/// Signs `xml` into `p7s` with the permissions CA of security directory `dir`.
inline CommandResult sign_with_permissions_ca(const std::filesystem::path& dir, const std::filesystem::path& xml,
                                              const std::filesystem::path& p7s) {
  return run_shell("openssl smime -sign -text -in " + xml.string() + " -out " + p7s.string() + " -signer " +
                   (dir / "permissions_ca.pem").string() + " -inkey " +
                   (dir / "ca" / "permissions_ca.key.pem").string());
}

}  // namespace osprey::test
