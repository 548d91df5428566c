// Grammar tests with the real engine: every corpus file and every fixture is tokenised and its
// scopes compared with a committed snapshot; targeted assertions pin what the issue asks for.
import assert from "node:assert/strict";
import { existsSync, readdirSync, readFileSync, statSync } from "node:fs";
import { basename, join, relative } from "node:path";
import { describe, it } from "node:test";
import { matchSnapshot } from "./snapshot";
import { corpusSkip, referencePlatform } from "./corpus";
import { extensionRoot, find, scopeSnapshot, tokenize, type Token } from "./textmate";

const corpusRoot = referencePlatform;
const corpusSkipped = corpusSkip();
const fixtureRoot = join(extensionRoot, "test", "fixtures", "grammar");

function walk(directory: string): string[] {
  return readdirSync(directory)
    .sort()
    .flatMap((name) => {
      const path = join(directory, name);
      return statSync(path).isDirectory() ? walk(path) : [path];
    });
}

function corpusFiles(): string[] {
  assert.ok(existsSync(corpusRoot), `corpus not found at ${corpusRoot}`);
  return walk(corpusRoot).filter((path) => path.endsWith(".lf") && basename(join(path, "..")) === "sources");
}

function has(token: Token, scope: string): boolean {
  return token.scopes.some((s) => s === scope || s.startsWith(scope + "."));
}

function only(tokens: Token[], text: string, line?: number): Token {
  const found = find(tokens, text).filter((token) => line === undefined || token.line === line);
  assert.ok(found.length > 0, `no token ${JSON.stringify(text)}${line ? ` on line ${line}` : ""}`);
  return found[0];
}

function inLine(tokens: Token[], line: number): Token[] {
  return tokens.filter((token) => token.line === line);
}

describe("corpus files", { skip: corpusSkipped }, () => {
  const files = corpusSkipped ? [] : corpusFiles();
  it("finds all 11 reference sources", () => {
    assert.equal(files.length, 11);
  });
  for (const path of files) {
    const name = basename(path, ".lf");
    it(`tokenises ${relative(corpusRoot, path)}`, async () => {
      const { tokens, finalDepth } = await tokenize(readFileSync(path, "utf8"));
      assert.equal(finalDepth, 1, "a region (script, type, HTML) stays open at the end of the file");
      // Desk's own tags (<step>) are "unrecognized" for VS Code's HTML grammar; everything else
      // in a valid file must be free of invalid.* scopes.
      const invalid = tokens.filter(
        (token) => token.scopes.some((scope) => scope.startsWith("invalid.")) && !has(token, "text.html.basic"),
      );
      assert.deepEqual(
        invalid.map((token) => `${token.line}: ${token.text}`),
        [],
        "valid corpus files get no invalid.* scope outside HTML",
      );
      for (const token of tokens) {
        if (token.text.includes("-->") && !has(token, "string") && !token.scopes.some((s) => s.includes("embedded"))) {
          assert.ok(!has(token, "comment"), `line ${token.line}: --> scoped as a comment`);
        }
      }
      matchSnapshot(`corpus.${name}`, scopeSnapshot(tokens));
    });
  }
});

describe("fixtures", () => {
  for (const name of readdirSync(fixtureRoot).filter((file) => file.endsWith(".lf")).sort()) {
    it(`tokenises ${name}`, async () => {
      const { tokens, finalDepth } = await tokenize(readFileSync(join(fixtureRoot, name), "utf8"));
      assert.equal(finalDepth, 1);
      matchSnapshot(`fixture.${basename(name, ".lf")}`, scopeSnapshot(tokens));
    });
  }
});

describe("targeted scopes", () => {
  it("scopes Lua in entry, exit and action scripts as source.lua", async () => {
    const { tokens } = await tokenize(
      [
        "m {",
        "  entry @{ if x then print(1) end }@",
        "  exit @{ local y = 2 }@",
        '  action child("a").port("p") @{ setResult(nil) }@',
        "}",
      ].join("\n"),
    );
    for (const [text, line, scope] of [
      ["if", 2, "keyword.control.lua"],
      ["print", 2, "support.function.builtin.lua"],
      ["local", 3, "storage.modifier.local.lua"],
      ["setResult", 4, "support.function.lf.lua"],
    ] as const) {
      const token = only(tokens, text, line);
      assert.ok(has(token, "source.lua"), `${text} is in source.lua`);
      assert.ok(has(token, "meta.embedded.block.lua"), `${text} is in meta.embedded.block.lua`);
      assert.ok(has(token, scope), `${text} has ${scope}: ${token.scopes.join(" ")}`);
    }
    assert.ok(has(only(tokens, "entry"), "keyword.control.entry.lf"));
    assert.ok(!has(only(tokens, "@{", 2), "source.lua"), "the delimiters stay LF");
    assert.ok(has(only(tokens, "child", 4), "support.function.builtin.lf"), "the action condition is LF");
    assert.ok(!has(only(tokens, "child", 4), "source.lua"));
  });

  it("never scopes --> as a comment, and scopes -- after code as one", async () => {
    const { tokens } = await tokenize(
      ["m {", "  --> a { port p true -- done", "  }", "  b {} --> c {}", "  --- > x", "  -- > y", "}"].join("\n"),
    );
    const arrows = find(tokens, "-->");
    assert.equal(arrows.length, 2);
    for (const arrow of arrows) {
      assert.ok(has(arrow, "keyword.operator.first-child.lf"));
      assert.ok(!has(arrow, "comment"));
    }
    const comment = inLine(tokens, 2).find((token) => token.text.includes("done"));
    assert.ok(comment && has(comment, "comment.line.double-dash.lf"));
    assert.ok(has(only(tokens, "true", 2), "constant.language.boolean.true.lf"), "the code before -- is code");
    assert.ok(inLine(tokens, 5).every((token) => token.text.trim() === "" || has(token, "comment")), "--- > is a comment");
    assert.ok(inLine(tokens, 6).every((token) => token.text.trim() === "" || has(token, "comment")), "-- > is a comment");
  });

  it("keeps -- and --> inside strings and scripts as their content", async () => {
    const { tokens } = await tokenize(['m {', '  port p "a -- b --> c" == x', '  entry @{ y = 1 -- lua }@', "}"].join("\n"));
    const string = inLine(tokens, 2).filter((token) => has(token, "string.quoted.double.lf"));
    assert.ok(string.some((token) => token.text.includes("a -- b --> c")));
    assert.ok(!string.some((token) => has(token, "comment")));
    assert.ok(has(only(tokens, "x", 2), "variable.other.lf"), "the line continues after the string");
    const luaComment = inLine(tokens, 3).find((token) => token.text.includes("-- lua"));
    assert.ok(luaComment && has(luaComment, "comment.line.double-dash.lua"));
    assert.ok(has(only(tokens, "}@", 3), "punctuation.section.embedded.end.lf"), "}@ ends the script even after a Lua comment");
  });

  it("scopes strings, escapes and bad escapes", async () => {
    const { tokens } = await tokenize(['m {', '  port p "a\\"b\\tc" == "\\q"', "}"].join("\n"));
    assert.ok(has(only(tokens, "\\\"", 2), "constant.character.escape.lf"));
    assert.ok(has(only(tokens, "\\t", 2), "constant.character.escape.lf"));
    assert.ok(has(only(tokens, "\\q", 2), "invalid.illegal.escape.lf"));
    assert.ok(has(only(tokens, "==", 2), "keyword.operator.comparison.lf"), "the escaped quote did not end the string");
  });

  it("scopes numbers as §2.7 says", async () => {
    const { tokens } = await tokenize(["m {} where { a: [1, 1.5, 60., 0., 2.5e-3, 1E6]; b: 1..2; c: 0x1F; d: 3px; e: .5; }"].join("\n"));
    for (const text of ["1", "1.5", "60.", "0.", "2.5e-3", "1E6", "2"]) {
      assert.ok(has(only(tokens, text), "constant.numeric.decimal.lf"), `${text} is a number`);
    }
    assert.ok(has(only(tokens, ".."), "keyword.operator.concatenation.lf"), "1..2 is 1 .. 2");
    for (const text of ["0x1F", "3px", ".5"]) {
      assert.ok(has(only(tokens, text), "invalid.illegal.numeric.lf"), `${text} is not a number`);
    }
  });

  it("scopes types, fields, arrays and interfaces", async () => {
    const { tokens } = await tokenize(
      [
        "m {",
        "  parameterType {",
        "    [16]float pose;",
        "    []int list;",
        "    { port done resultType string } worker;",
        "  }",
        "  resultType bool",
        "  port p true",
        "}",
      ].join("\n"),
    );
    assert.ok(has(only(tokens, "parameterType"), "keyword.other.type-declaration.parameterType.lf"));
    assert.ok(has(only(tokens, "float"), "storage.type.primitive.lf"));
    assert.ok(has(only(tokens, "16"), "constant.numeric.integer.lf"));
    assert.ok(has(only(tokens, "pose"), "variable.other.field.lf"));
    assert.ok(has(only(tokens, "int"), "storage.type.primitive.lf"));
    assert.ok(has(only(tokens, "done"), "entity.name.function.port.lf"));
    assert.ok(has(only(tokens, "string", 5), "storage.type.primitive.lf"));
    assert.ok(has(only(tokens, "worker"), "variable.other.field.lf"));
    assert.ok(has(only(tokens, "bool", 7), "storage.type.primitive.lf"));
    assert.ok(has(only(tokens, "port", 8), "keyword.other.port.lf"), "the type declaration ended after bool");
    assert.ok(has(only(tokens, "p", 8), "entity.name.function.port.lf"));
  });

  it("scopes states, links, targets and structural keywords used as names", async () => {
    const { tokens } = await tokenize(
      [
        "app {",
        "  port entry child(\"a\").port(\"done\")",
        "  --> a <- move_to { port done -> b }",
        "  b <- parameter.worker { port done }",
        "  barrier c { -> a -> b }",
        "} where { entry: 1; }",
      ].join("\n"),
    );
    assert.ok(has(only(tokens, "app"), "entity.name.type.state.lf"));
    assert.ok(has(only(tokens, "entry", 2), "entity.name.function.port.lf"), "a structural keyword as a port name");
    assert.ok(has(only(tokens, "port", 2), "keyword.other.port.lf"));
    assert.ok(has(find(tokens, "port").filter((t) => t.line === 2)[1], "entity.name.function.member.lf"), ".port( is a member call");
    assert.ok(has(only(tokens, "a", 3), "entity.name.type.state.lf"));
    assert.ok(has(only(tokens, "<-", 3), "keyword.operator.link.lf"));
    assert.ok(has(only(tokens, "move_to"), "entity.name.type.library.lf"));
    assert.ok(has(only(tokens, "b", 3), "entity.name.type.state.target.lf"));
    assert.ok(has(only(tokens, "parameter", 4), "variable.language.parameter.lf"), "a dynamic link target is an expression");
    assert.ok(has(only(tokens, "c", 5), "entity.name.type.state.barrier.lf"));
    assert.ok(has(only(tokens, "a", 5), "entity.name.type.state.target.lf"));
    assert.ok(has(only(tokens, "entry", 6), "variable.other.property.lf"), "a structural keyword as a where field");
  });

  it("embeds HTML in contextMenu, image and components, and Markdown in description", async () => {
    const { tokens, finalDepth } = await tokenize(
      [
        "app {",
        "  clientData {",
        '    contextMenu: @{ <step id="a"><!-- note --></step> }@;',
        "    image: @{ <svg></svg> }@;",
        "    components: @{ <div></div> }@;",
        "    description: @{",
        "      Moves **fast**, see `x`.",
        "    }@;",
        '    name: "App";',
        "  }",
        "}",
      ].join("\n"),
    );
    assert.equal(finalDepth, 1);
    for (const [tag, line] of [["step", 3], ["svg", 4], ["div", 5]] as const) {
      const token = only(tokens, tag, line);
      assert.ok(has(token, "text.html.basic"), `${tag} is in text.html.basic`);
      assert.ok(has(token, "meta.embedded.block.html"));
      assert.ok(has(token, "entity.name.tag"), `${tag} is an HTML tag: ${token.scopes.join(" ")}`);
    }
    const htmlComment = inLine(tokens, 3).find((token) => token.text.includes("note"));
    assert.ok(htmlComment && has(htmlComment, "comment.block.html"));
    const bold = only(tokens, "fast", 7);
    assert.ok(has(bold, "text.html.markdown") && has(bold, "markup.bold.markdown"));
    assert.ok(has(only(tokens, "x", 7), "markup.inline.raw.string.markdown"));
    assert.ok(has(only(tokens, "name", 9), "variable.other.property.lf"), "LF resumes after the scripts");
    assert.ok(!has(only(tokens, "name", 9), "text.html.basic"));
  });

  it("keeps string and operator scopes on a port condition continued on the next line", async () => {
    // As in Franka's plug_in_vision.lf: `.status == "success" -> finish` on its own line.
    const { tokens, finalDepth } = await tokenize(
      readFileSync(join(fixtureRoot, "continued_condition.lf"), "utf8"),
    );
    assert.equal(finalDepth, 1);
    for (const line of [4, 6, 8, 10]) {
      const row = inLine(tokens, line);
      const quoted = row.find((token) => token.text === "success");
      assert.ok(quoted && has(quoted, "string.quoted.double.lf"), `line ${line}: "success" is a string`);
      const equals = row.find((token) => token.text === "==");
      assert.ok(equals && has(equals, "keyword.operator.comparison.lf"), `line ${line}: == is an operator`);
      const arrow = row.find((token) => token.text === "->");
      assert.ok(arrow && has(arrow, "keyword.operator.transition.lf"), `line ${line}: -> is a transition`);
      const target = row.find((token) => token.text === "finish");
      assert.ok(target && has(target, "entity.name.type.state.target.lf"), `line ${line}: finish is the target`);
    }
    assert.ok(has(only(tokens, "status", 4), "variable.other.member.lf"));
    // Issue 24's case: a port named `continue` (a Lua keyword, not an LF one).
    assert.ok(has(only(tokens, "continue", 9), "entity.name.function.port.lf"), "continue is the port's name");
    assert.ok(has(only(tokens, "gripper", 9), "string.quoted.double.lf"));
    assert.ok(has(only(tokens, "status", 10), "variable.other.member.lf"));
  });

  it("keeps an unknown clientData script a plain string", async () => {
    const { tokens } = await tokenize(["app {", "  clientData { note: @{ if then }@; }", "}"].join("\n"));
    const content = inLine(tokens, 2).find((token) => token.text.includes("if then"));
    assert.ok(content && has(content, "string.unquoted.script.lf"));
    assert.ok(!has(content, "source.lua"));
  });
});
