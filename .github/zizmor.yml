# zizmor (the pre-commit hook): GitHub's own actions are pinned by their release tag (a full
# version, which dependabot keeps up to date); any other action would be pinned by its commit hash.
rules:
  unpinned-uses:
    config:
      policies:
        "actions/*": ref-pin
        "*": hash-pin
