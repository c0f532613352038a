// The security directory's layout and Cyclone's <Security> configuration (docs/security.md).
#include "osprey/dds/security.hpp"

#include <algorithm>
#include <cctype>

#include "osprey/value.hpp"

namespace osprey::dds {
namespace fs = std::filesystem;
namespace {

bool plain_identity_name(const std::string& name) {
  return !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
  });
}

/// "file:/abs/path", refused if the path could change the XML around it.
std::string file_uri(const fs::path& p, const std::string& what) {
  const std::string s = p.string();
  const bool unsafe = std::any_of(s.begin(), s.end(), [](char c) {
    return c == '<' || c == '>' || c == '&' || c == '"' || c == '\'' || static_cast<unsigned char>(c) < 0x20;
  });
  if (unsafe || !p.is_absolute())
    throw InputError("DDS security: the " + what + " path '" + s +
                     "' must be absolute and free of the characters < > & \" ' and control characters");
  return "file:" + s;
}

}  // namespace

SecurityFiles identity_files(const fs::path& dir, const std::string& name) {
  if (!plain_identity_name(name))
    throw InputError("DDS security: identity name '" + name + "' must be letters, digits, '_' and '-'");
  const fs::path d = fs::absolute(dir).lexically_normal();
  SecurityFiles f;
  f.name = name;
  f.identity_ca = d / "identity_ca.pem";
  f.permissions_ca = d / "permissions_ca.pem";
  f.governance = d / "governance.p7s";
  f.identity_certificate = d / (name + ".cert.pem");
  f.private_key = d / (name + ".key.pem");
  f.permissions = d / (name + ".permissions.p7s");
  return f;
}

SecurityFiles identity_from_argument(const std::string& dir_and_name) {
  const fs::path p(dir_and_name);
  const std::string name = p.filename().string();
  if (name.empty() || !plain_identity_name(name))
    throw InputError("--identity '" + dir_and_name +
                     "' must be DIR/NAME: the security directory (scripts/osprey-dev certs) and an identity in it, "
                     "e.g. certs/ground for certs/ground.cert.pem");
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  if (!fs::is_directory(dir))
    throw InputError("--identity '" + dir_and_name + "': '" + dir.string() + "' is not a directory");
  return identity_files(dir, name);
}

std::string security_xml(const SecurityFiles& f) {
  std::string xml = "<Security><Authentication>";
  xml +=
      "<Library initFunction=\"init_authentication\" finalizeFunction=\"finalize_authentication\" "
      "path=\"dds_security_auth\"/>";
  xml += "<IdentityCA>" + file_uri(f.identity_ca, "identity CA") + "</IdentityCA>";
  xml += "<IdentityCertificate>" + file_uri(f.identity_certificate, "identity certificate") + "</IdentityCertificate>";
  xml += "<PrivateKey>" + file_uri(f.private_key, "private key") + "</PrivateKey>";
  xml += "</Authentication><Cryptographic>";
  xml += "<Library initFunction=\"init_crypto\" finalizeFunction=\"finalize_crypto\" path=\"dds_security_crypto\"/>";
  xml += "</Cryptographic><AccessControl>";
  xml +=
      "<Library initFunction=\"init_access_control\" finalizeFunction=\"finalize_access_control\" "
      "path=\"dds_security_ac\"/>";
  xml += "<PermissionsCA>" + file_uri(f.permissions_ca, "permissions CA") + "</PermissionsCA>";
  xml += "<Governance>" + file_uri(f.governance, "governance") + "</Governance>";
  xml += "<Permissions>" + file_uri(f.permissions, "permissions") + "</Permissions>";
  xml += "</AccessControl></Security>";
  return xml;
}

}  // namespace osprey::dds
