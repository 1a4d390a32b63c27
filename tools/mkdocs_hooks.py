"""mkdocs hooks of the documentation site (mkdocs.yml): links from docs/ pages to repository files outside docs/
(``../CONTRIBUTING.md``, ``../CHANGELOG.md``) become the file's name in code, since the site holds docs/ only."""

import re

_OUTSIDE = re.compile(r"\[([^\]]+)\]\(\.\./([^)#\s]+)(#[^)\s]*)?\)")


def on_page_markdown(markdown, page, config, files):
    if not page.file.src_uri.count("/"):  # pages at docs/ level link ../X; deeper ones are not touched
        return _OUTSIDE.sub(lambda m: f"{m.group(1)} (`{m.group(2)}` in the repository)", markdown)
    return markdown
