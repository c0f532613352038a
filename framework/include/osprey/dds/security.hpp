// DDS Security (docs/security.md): the files one participant authenticates and is authorized
// with, their layout in a security directory, the <Security> part of the Cyclone config, and the
// checks `osprey check` runs on them. Plain C++: this header includes neither Cyclone nor OpenSSL.
//
// A security directory (made by `scripts/osprey-dev certs GRAPH DIR`) holds
//   identity_ca.pem, permissions_ca.pem, governance.p7s        shared by every identity
//   NAME.cert.pem, NAME.key.pem, NAME.permissions.p7s          one identity NAME (a process)
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace osprey::dds {

struct SecurityFiles {
  /// Absolute paths.
  std::filesystem::path identity_ca, identity_certificate, private_key, permissions_ca, governance, permissions;
  /// The identity's name (its files' stem), for messages.
  std::string name;

  bool operator==(const SecurityFiles&) const = default;
};

/// The files of identity `name` in security directory `dir` (made absolute; not checked here).
SecurityFiles identity_files(const std::filesystem::path& dir, const std::string& name);

/// "--identity DIR/NAME": identity NAME in DIR. Throws InputError if it is not of that form.
SecurityFiles identity_from_argument(const std::string& dir_and_name);

/// Cyclone's <Security> element (authentication, access control and cryptography plugins by
/// their default names, which Debian's libddsc finds in its private folder). Throws InputError
/// if a path cannot be written into the XML.
std::string security_xml(const SecurityFiles& files);

/// What an identity must be allowed by its permissions: the topics it writes and reads.
struct IdentityNeeds {
  std::uint32_t domain = 0;
  std::vector<std::string> publish, subscribe;
  /// Topics that belong to other identities: the permissions must not let this one write them.
  std::vector<std::string> not_publish;
  /// "encrypt" or "sign": what the governance document must say of discovery and data.
  std::string protection = "encrypt";
};

/// Checks the identity's files with OpenSSL: present, parseable, certificates within their
/// validity and issued by the identity CA, key matching the certificate, governance and
/// permissions S/MIME-signed by the permissions CA, the permissions' grant for the certificate's
/// subject valid now, on `needs.domain`, allowing exactly what `needs` lists, and the governance
/// protecting as `needs.protection` says. Returns one message per problem, each naming the file.
std::vector<std::string> check_identity(const SecurityFiles& files, const IdentityNeeds& needs);

}  // namespace osprey::dds
