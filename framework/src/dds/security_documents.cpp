#include "security_documents.hpp"

#include <fnmatch.h>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <optional>

#include "osprey/core/text.hpp"

namespace osprey::dds {
namespace {

std::string trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r\n");
  return std::string(s.substr(b, e - b + 1));
}

std::string without_comments(std::string_view xml) {
  std::string out;
  std::size_t at = 0;
  while (true) {
    const auto open = xml.find("<!--", at);
    out.append(xml.substr(at, open == std::string_view::npos ? std::string_view::npos : open - at));
    if (open == std::string_view::npos) break;
    const auto close = xml.find("-->", open + 4);
    if (close == std::string_view::npos) break;
    at = close + 3;
  }
  return out;
}

/// The value of attribute `name` in the opening tag text `tag` (e.g. `grant name="air"`).
std::string attribute(std::string_view tag, std::string_view name) {
  const auto at = tag.find(std::string(name) + "=\"");
  if (at == std::string_view::npos) return {};
  const auto begin = at + name.size() + 2, end = tag.find('"', begin);
  return end == std::string_view::npos ? std::string() : std::string(tag.substr(begin, end - begin));
}

/// <grant name="..."> elements: (name, content).
std::vector<std::pair<std::string, std::string>> grants(std::string_view xml) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t at = 0;
  while ((at = xml.find("<grant", at)) != std::string_view::npos) {
    const auto tag_end = xml.find('>', at), close = xml.find("</grant>", at);
    if (tag_end == std::string_view::npos || close == std::string_view::npos) break;
    out.emplace_back(attribute(xml.substr(at, tag_end - at), "name"),
                     std::string(xml.substr(tag_end + 1, close - tag_end - 1)));
    at = close;
  }
  return out;
}

/// A DN as its sorted "key=value" parts: the order of the parts does not matter.
std::vector<std::string> dn_parts(const std::string& dn) {
  std::vector<std::string> parts;
  std::string cur;
  for (std::size_t i = 0; i < dn.size(); ++i) {
    if (dn[i] == '\\' && i + 1 < dn.size()) {
      cur += dn[i];
      cur += dn[++i];
    } else if (dn[i] == ',' || dn[i] == '/') {
      if (!trim(cur).empty()) parts.push_back(trim(cur));
      cur.clear();
    } else {
      cur += dn[i];
    }
  }
  if (!trim(cur).empty()) parts.push_back(trim(cur));
  for (std::string& p : parts) {
    const auto eq = p.find('=');
    if (eq != std::string::npos) p = trim(p.substr(0, eq)) + "=" + trim(p.substr(eq + 1));
  }
  std::sort(parts.begin(), parts.end());
  return parts;
}

/// "2026-12-01T00:00:00" (UTC) as seconds since the epoch.
std::optional<std::time_t> utc_time(const std::string& s) {
  std::tm tm{};
  if (std::sscanf(s.c_str(), "%d-%d-%dT%d:%d:%d", &tm.tm_year, &tm.tm_mon, &tm.tm_mday, &tm.tm_hour, &tm.tm_min,
                  &tm.tm_sec) != 6)
    return std::nullopt;
  tm.tm_year -= 1900;
  tm.tm_mon -= 1;
  return timegm(&tm);
}

bool covers_domain(const std::string& domains, std::uint32_t domain) {
  for (const std::string& id : xml_elements(domains, "id"))
    if (id == std::to_string(domain)) return true;
  for (const std::string& range : xml_elements(domains, "id_range")) {
    const auto min = xml_elements(range, "min"), max = xml_elements(range, "max");
    const long lo = min.empty() ? 0 : std::atol(min[0].c_str());
    const long hi = max.empty() ? 230 : std::atol(max[0].c_str());
    if (lo <= static_cast<long>(domain) && static_cast<long>(domain) <= hi) return true;
  }
  return false;
}

bool matches(const std::vector<std::string>& patterns, const std::string& topic) {
  return std::any_of(patterns.begin(), patterns.end(),
                     [&](const std::string& p) { return fnmatch(p.c_str(), topic.c_str(), 0) == 0; });
}

/// The topic patterns of every <publish> (or <subscribe>) block of `rules`.
std::vector<std::string> rule_topics(const std::vector<std::string>& rules, std::string_view block) {
  std::vector<std::string> out;
  for (const std::string& r : rules)
    for (const std::string& b : xml_elements(r, block))
      for (const std::string& t : xml_elements(b, "topic")) out.push_back(t);
  return out;
}

std::string upper(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
  return s;
}

}  // namespace

std::vector<std::string> xml_elements(std::string_view xml_in, std::string_view tag) {
  const std::string xml = without_comments(xml_in);
  const std::string open = "<" + std::string(tag), close = "</" + std::string(tag) + ">";
  std::vector<std::string> out;
  std::size_t at = 0;
  while ((at = xml.find(open, at)) != std::string::npos) {
    const char next = at + open.size() < xml.size() ? xml[at + open.size()] : '\0';
    const auto tag_end = xml.find('>', at);
    if (tag_end == std::string::npos) break;
    if (next != '>' && next != ' ' && next != '\t' && next != '\n' && next != '\r' && next != '/') {
      at = tag_end;
      continue;  // a longer tag name (<topics> for <topic>)
    }
    if (xml[tag_end - 1] == '/') {  // <tag/>
      out.emplace_back();
      at = tag_end;
      continue;
    }
    const auto end = xml.find(close, tag_end);
    if (end == std::string::npos) break;
    out.push_back(trim(std::string_view(xml).substr(tag_end + 1, end - tag_end - 1)));
    at = end + close.size();
  }
  return out;
}

std::vector<std::string> check_governance(const std::string& xml, const IdentityNeeds& needs) {
  std::vector<std::string> problems;
  const std::string domain = std::to_string(needs.domain);
  std::optional<std::string> rule;
  for (const std::string& r : xml_elements(xml, "domain_rule")) {
    const auto domains = xml_elements(r, "domains");
    if (!domains.empty() && covers_domain(domains[0], needs.domain)) {
      rule = r;
      break;
    }
  }
  if (!rule) return {"no <domain_rule> covers DDS domain " + domain + " (the deploy's 'domain')"};
  const auto value = [&](std::string_view in, std::string_view tag) {
    const auto v = xml_elements(in, tag);
    return v.empty() ? std::string() : upper(v[0]);
  };
  if (value(*rule, "allow_unauthenticated_participants") != "FALSE")
    problems.push_back("domain " + domain + " allows unauthenticated participants; expected false");
  if (value(*rule, "enable_join_access_control") != "TRUE")
    problems.push_back("domain " + domain + " does not enable join access control; expected true");
  const std::string kind = needs.protection == "sign" ? "SIGN" : "ENCRYPT";
  const auto expect_kind = [&](std::string_view in, std::string_view tag, const std::string& where) {
    const std::string v = value(in, tag);
    if (v.rfind(kind, 0) != 0)
      problems.push_back(where + " <" + std::string(tag) + "> is '" + v + "'; deploy.security protection '" +
                         needs.protection + "' expects " + kind);
  };
  expect_kind(*rule, "discovery_protection_kind", "domain " + domain);
  expect_kind(*rule, "liveliness_protection_kind", "domain " + domain);
  const auto topic_rules = xml_elements(*rule, "topic_rule");
  if (topic_rules.empty()) problems.push_back("domain " + domain + " has no <topic_rule>");
  for (const std::string& t : topic_rules) {
    const std::string where = "topic rule '" + value(t, "topic_expression") + "'";
    if (value(t, "enable_read_access_control") != "TRUE" || value(t, "enable_write_access_control") != "TRUE")
      problems.push_back(where + " does not enable read and write access control; expected true for both");
    expect_kind(t, "data_protection_kind", where);
  }
  return problems;
}

std::vector<std::string> check_permissions(const std::string& xml, const std::string& subject,
                                           const IdentityNeeds& needs) {
  const auto all = grants(xml);
  const auto it = std::find_if(all.begin(), all.end(), [&](const auto& g) {
    const auto s = xml_elements(g.second, "subject_name");
    return !s.empty() && dn_parts(s[0]) == dn_parts(subject);
  });
  if (it == all.end()) return {"no <grant> for the certificate's subject '" + subject + "'"};
  std::vector<std::string> problems;
  const std::string grant = "grant '" + it->first + "'";
  const auto before = xml_elements(it->second, "not_before"), after = xml_elements(it->second, "not_after");
  const auto from = before.empty() ? std::nullopt : utc_time(before[0]);
  const auto to = after.empty() ? std::nullopt : utc_time(after[0]);
  const std::time_t now = std::time(nullptr);
  if (!from || !to)
    problems.push_back(grant + " has no <validity> with <not_before> and <not_after> (YYYY-MM-DDThh:mm:ss)");
  else if (now < *from)
    problems.push_back(grant + " is not valid before " + before[0]);
  else if (now > *to)
    problems.push_back(grant + " expired at " + after[0]);
  std::vector<std::string> rules;
  for (const std::string& r : xml_elements(it->second, "allow_rule")) {
    const auto domains = xml_elements(r, "domains");
    if (!domains.empty() && covers_domain(domains[0], needs.domain)) rules.push_back(r);
  }
  if (rules.empty()) problems.push_back(grant + " has no <allow_rule> for DDS domain " + std::to_string(needs.domain));
  const auto publish = rule_topics(rules, "publish"), subscribe = rule_topics(rules, "subscribe");
  for (const std::string& t : needs.publish)
    if (!matches(publish, t)) problems.push_back(grant + " does not allow publishing '" + t + "', which it writes");
  for (const std::string& t : needs.subscribe)
    if (!matches(subscribe, t))
      problems.push_back(grant + " does not allow subscribing to '" + t + "', which it reads");
  for (const std::string& t : needs.not_publish)
    if (matches(publish, t))
      problems.push_back(grant + " allows publishing '" + t + "', which only another process of the deployment writes");
  return problems;
}

}  // namespace osprey::dds
