#!/usr/bin/env python3
"""Lists the functions of the tree longer than a number of lines (default 80), longest first.

    scripts/function-lengths.py [MAX_LINES] [FOLDER...]   (default: 80, twin planners bench)

A function is a brace block opened at namespace or class level by a line with a parenthesis
(definitions, not namespaces, classes, enums or tables of data); its length counts the lines
from its signature's first line to its closing brace. Strings, characters and comments are
skipped when braces are matched. Tables (a block whose opening line has '=' before its brace and
no parameter list, such as `static const ... t = {`) are not functions and are not counted.
"""
import os
import re
import sys


def strip(text):
    # Blank out comments, strings and character literals, keeping line breaks.
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith('//', i):
            j = text.find('\n', i)
            j = n if j < 0 else j
            out.append(' ' * (j - i)); i = j
        elif text.startswith('/*', i):
            j = text.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append(''.join(ch if ch == '\n' else ' ' for ch in text[i:j])); i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = ')' + m.group(1) + '"' if m else '"'
            j = text.find(end, i + 2)
            j = n if j < 0 else j + len(end)
            out.append(''.join(ch if ch == '\n' else ' ' for ch in text[i:j])); i = j
        elif c in '"\'':
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == '\\' else 1
            out.append(' ' * (j + 1 - i)); i = j + 1
        else:
            out.append(c); i += 1
    return ''.join(out)


def functions(path):
    text = strip(open(path, encoding='utf-8', errors='replace').read())
    lines = text.split('\n')
    stack = []  # (kind, start line)
    found = []
    for no, line in enumerate(lines, 1):
        for k, ch in enumerate(line):
            if ch == '{':
                head = line[:k]
                # The signature may begin on earlier lines: look back to the last ; { or }.
                back, j = head, no - 2
                while j >= 0 and not re.search(r'[;{}]\s*$', lines[j]) and lines[j].strip() != '' \
                        and len(back) < 2000:
                    back = lines[j] + '\n' + back
                    j -= 1
                start = j + 2
                outer = all(kind in ('namespace', 'class') for kind, _ in stack)
                sig = back.strip()
                if re.match(r'^(namespace|extern)\b', sig):
                    kind = 'namespace'
                elif re.search(r'\b(class|struct|union|enum)\b[^()]*$', sig):
                    kind = 'class'
                elif outer and '(' in sig and not re.search(r'=\s*$', sig) and \
                        not re.search(r'\)\s*=\s*\{?$', sig):
                    kind = 'function'
                else:
                    kind = 'block'
                stack.append((kind, start if kind == 'function' else no))
            elif ch == '}' and stack:
                kind, start = stack.pop()
                if kind == 'function':
                    found.append((no - start + 1, path, start))
    return found


def main():
    args = sys.argv[1:]
    limit = int(args.pop(0)) if args and args[0].isdigit() else 80
    folders = args or ['twin', 'planners', 'bench']
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..')
    rows = []
    for folder in folders:
        for base, _, files in os.walk(os.path.join(root, folder)):
            for f in files:
                if f.endswith(('.cpp', '.h')):
                    rows += functions(os.path.join(base, f))
    long_ones = sorted((r for r in rows if r[0] > limit), reverse=True)
    for length, path, start in long_ones:
        print(f'{length:5d}  {os.path.relpath(path, root)}:{start}')
    print(f'{len(long_ones)} functions over {limit} lines (of {len(rows)})')


if __name__ == '__main__':
    main()
