//! The page around a report: one self-contained HTML file (inline CSS, SVG and a few lines of
//! script for the filters; nothing fetched), the summary table, and the filter that shows the
//! cases whose name matches and whose verdict is chosen, counting what it shows.

/// Text for HTML content and attribute values: the JUnit writer's attribute escape (`&`, `<`,
/// `>`, `"`, and characters XML cannot carry).
pub(crate) use crate::report::junit::xml_attr as esc;

const STYLE: &str = "body{font-family:sans-serif;margin:24px;color:#222}\
table{border-collapse:collapse;margin:8px 0}td,th{border:1px solid #ccc;padding:3px 8px;text-align:left;font-size:13px}\
th{background:#f2f2f2}.pass{color:#176c2b}.fail{color:#b3261e;font-weight:bold}.error{color:#8a5a00;font-weight:bold}\
.regression{color:#b3261e}.improvement{color:#176c2b}.note{color:#555}\
section.case{border-top:2px solid #ddd;margin-top:24px;padding-top:8px}\
#filters{position:sticky;top:0;background:white;padding:8px 0;border-bottom:1px solid #ddd}";

/// The filter: every `tr.row` of the summary and every `section.case` carries `data-name`
/// and `data-verdict`; what matches the text box and the verdict choice shows.
const SCRIPT: &str = "function applyFilter(){\
var q=document.getElementById('q').value.toLowerCase();\
var v=document.getElementById('v').value;var shown=0,total=0;\
document.querySelectorAll('tr.row').forEach(function(r){total++;\
var ok=r.dataset.name.toLowerCase().indexOf(q)>=0&&(v==='all'||r.dataset.verdict===v);\
r.style.display=ok?'':'none';if(ok)shown++;});\
document.querySelectorAll('section.case').forEach(function(s){\
var ok=s.dataset.name.toLowerCase().indexOf(q)>=0&&(v==='all'||s.dataset.verdict===v);\
s.style.display=ok?'':'none';});\
document.getElementById('count').textContent=shown+' of '+total+' cases shown';}\
document.addEventListener('DOMContentLoaded',applyFilter);";

/// The whole page: `title`, a header paragraph, the summary table rows (each a `<tr
/// class="row" ...>`) and the case sections.
pub fn page(title: &str, header: &str, summary_head: &str, rows: &str, sections: &str) -> String {
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{t}</title>\
         <style>{STYLE}</style><script>{SCRIPT}</script></head><body>\n<h1>{t}</h1>\n{header}\n\
         <div id=\"filters\">filter: <input id=\"q\" oninput=\"applyFilter()\" placeholder=\"case name\"> \
         <select id=\"v\" onchange=\"applyFilter()\"><option value=\"all\">every verdict</option>\
         <option value=\"pass\">pass</option><option value=\"fail\">fail</option>\
         <option value=\"error\">error</option></select> <span id=\"count\"></span></div>\n\
         <table><thead><tr>{summary_head}</tr></thead><tbody>\n{rows}</tbody></table>\n{sections}\
         </body></html>\n",
        t = esc(title)
    )
}
