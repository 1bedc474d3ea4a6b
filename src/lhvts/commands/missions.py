"""``lhvts missions [--path NAME]``: list the built-in missions, or print where one is."""

from __future__ import annotations


def main(args) -> int:
    from lhvts.input import builtin_missions, builtin_path

    name = getattr(args, "path", None)
    if name:
        print(builtin_path(name))  # InputError (exit 2, did-you-mean) for an unknown name
        return 0
    missions = builtin_missions()
    width = max((len(n) for n in missions), default=0)
    for n, (_, description) in missions.items():
        print(f"{n:<{width}}  {description}".rstrip())
    return 0
