// The content of DDS Security's signed documents (OMG DDS Security 1.1, §9.4.1.2 governance and
// §9.4.1.3 permissions), as `osprey check` reads them after their signature verified. Private.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "osprey/dds/security.hpp"

namespace osprey::dds {

/// The contents of every <tag ...>...</tag> element in `xml` (comments removed first; an
/// element does not nest inside one of its own tag). Trimmed.
std::vector<std::string> xml_elements(std::string_view xml, std::string_view tag);

/// Problems of a governance document for `needs`: no rule for its domain, unauthenticated
/// participants allowed, no join or read/write access control, or a protection weaker or other
/// than `needs.protection` for discovery, liveliness or data.
std::vector<std::string> check_governance(const std::string& xml, const IdentityNeeds& needs);

/// Problems of a permissions document for the certificate subject `subject` (RFC 2253): no grant
/// for it, a grant not valid now or not for `needs.domain`, a topic of `needs.publish` /
/// `needs.subscribe` it does not allow, or one of `needs.not_publish` it allows to publish.
std::vector<std::string> check_permissions(const std::string& xml, const std::string& subject,
                                           const IdentityNeeds& needs);

}  // namespace osprey::dds
