import '../src/app/study/admin.ts';
